# dextwin-server in a container: built on Debian 12, run as a non-root user on Mesa's llvmpipe,
# or on an NVIDIA GPU through the NVIDIA container runtime (glvnd picks the vendor's EGL).
#   docker build -f docker/Dockerfile -t dextwin .
#   docker run --rm -p 127.0.0.1:8080:8080 dextwin                 # the demo, open the URL
#   docker run --rm --gpus all -e NVIDIA_DRIVER_CAPABILITIES=graphics,utility \
#       -p 127.0.0.1:8080:8080 dextwin                             # the same on the GPU
# Inside the container the server binds 0.0.0.0 (the port mapping decides who reaches it);
# mount a token file and pass --token-file when it is reachable beyond this machine.

FROM debian:12 AS build
WORKDIR /src
COPY . .
RUN DEXTWIN_NO_TESTS=1 ./.ci/install-deps \
    && cmake --preset release -DDEXTWIN_BUILD_TESTS=OFF -DDEXTWIN_BUILD_BENCHMARKS=OFF \
    && cmake --build --preset release --target dextwin-server dextwin

FROM debian:12-slim
# The libraries the two binaries link (their -dev packages stay in the build stage), Mesa's EGL
# and llvmpipe, and glvnd's dispatch libraries for the NVIDIA runtime to plug its EGL into.
RUN apt-get update \
    && apt-get install -y --no-install-recommends \
       libopenimageio2.4 libprotobuf32 libgrpc++1.51 libtbb12 libspdlog1.10 libfmt9 \
       libboost-json1.81.0 libmeshoptimizer2d libegl1 libopengl0 libglvnd0 \
       libgl1-mesa-dri libegl-mesa0 \
    && rm -rf /var/lib/apt/lists/* \
    && useradd --system --create-home --home-dir /var/lib/dextwin dextwin
COPY --from=build /src/build/release/server/dextwin-server /src/build/release/client/dextwin \
     /usr/local/bin/
COPY --from=build /src/server/scenes /usr/share/dextwin/scenes
# The environments (blender-data's CC0 HDRIs and their licence) without the rest of blender-data.
COPY --from=build /usr/share/blender/datafiles/studiolights/world \
     /usr/share/blender/datafiles/studiolights/world
ENV NVIDIA_DRIVER_CAPABILITIES=graphics,utility
USER dextwin
WORKDIR /var/lib/dextwin
EXPOSE 8080 50051
CMD ["dextwin-server", "--demo", "--http", "0.0.0.0:8080", "--grpc", "0.0.0.0:50051"]
