# Builds dextwin and runs its tests on Debian 12, the way .ci/run does on a bare machine.
#   docker build -f docker/Dockerfile -t dextwin .
#   docker run --rm dextwin                      # the demo: pocket scene simulated, report printed
FROM debian:12
WORKDIR /src
COPY . .
RUN ./.ci/install-deps \
    && cmake --preset release \
    && cmake --build --preset release \
    && ctest --preset release
CMD ["cmake", "--build", "--preset", "release", "--target", "demo"]
