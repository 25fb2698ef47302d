# The server and a producer that records the pocket scene and replays it at machine speed, a
# new session each round (the browser's session picker shows them).
#   docker compose -f docker/compose.yaml up --build     then open http://127.0.0.1:8080/
services:
  server:
    build:
      context: ..
      dockerfile: docker/Dockerfile
    image: dextwin
    command: ["dextwin-server", "--no-demo", "--http", "0.0.0.0:8080", "--grpc", "0.0.0.0:50051"]
    ports:
      - "127.0.0.1:8080:8080"
      - "127.0.0.1:50051:50051"
  producer:
    image: dextwin
    depends_on: [server]
    command:
      - sh
      - -c
      - >-
        dextwin record /usr/share/dextwin/scenes/pocket.json --out /tmp/pocket.dxr &&
        i=1; while true; do
        dextwin replay /tmp/pocket.dxr --server http://server:8080 --session pocket-$$i --speed 1
        || sleep 2; i=$$((i + 1)); done
