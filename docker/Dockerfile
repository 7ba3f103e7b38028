# skelseg in a container: Debian 12, the same dependency script as the README and CI.
#   docker build -f docker/Dockerfile -t skelseg .
#   docker run --rm -v "$PWD/data:/data" -v "$PWD/out:/out" skelseg run --scan /data/sample/scan ...
#   docker run --rm -v /farm/spool:/spool --entrypoint skelsegd skelseg --spool /spool
# Two stages: the build stage has the compilers and -dev packages; the image keeps only the
# two executables and the packages of the shared libraries they load
# (docker/runtime_packages.sh), about a third of the build stage's size.
# Tested without a Docker engine by docker/test_image.sh (buildah).
FROM debian:12 AS build
ENV DEBIAN_FRONTEND=noninteractive SKELSEG_NO_TOOLS=1
WORKDIR /src
COPY scripts/install_deps.sh scripts/install_deps.sh
RUN bash scripts/install_deps.sh && rm -rf /var/lib/apt/lists/*
COPY . .
RUN cmake -S . -B /build -G Ninja -DCMAKE_BUILD_TYPE=Release -DSKELSEG_BUILD_TESTS=OFF -DSKELSEG_BUILD_BENCH=OFF \
 && cmake --build /build --parallel \
 && install -m 0755 /build/skelseg /build/skelsegd /usr/local/bin/ \
 && bash docker/runtime_packages.sh /usr/local/bin/skelseg /usr/local/bin/skelsegd > /runtime-packages.txt \
 && rm -rf /build

FROM debian:12
ENV DEBIAN_FRONTEND=noninteractive
COPY --from=build /runtime-packages.txt /usr/local/share/skelseg/runtime-packages.txt
RUN apt-get update -qq \
 && apt-get install -y -qq --no-install-recommends $(cat /usr/local/share/skelseg/runtime-packages.txt) \
 && rm -rf /var/lib/apt/lists/*
COPY --from=build /usr/local/bin/skelseg /usr/local/bin/skelsegd /usr/local/bin/
# Fails the build when a library is missing.
RUN skelseg --version && skelsegd --help > /dev/null
ENTRYPOINT ["skelseg"]
CMD ["--help"]
