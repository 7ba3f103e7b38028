# skelseg in a container: Debian 12, the same dependency script as the README and CI.
#   docker build -f docker/Dockerfile -t skelseg .
#   docker run --rm -v "$PWD/data:/data" -v "$PWD/out:/out" skelseg run --scan /data/sample/scan ...
#   docker run --rm -v /farm/spool:/spool --entrypoint skelsegd skelseg --spool /spool
FROM debian:12
ENV DEBIAN_FRONTEND=noninteractive SKELSEG_NO_TOOLS=1
WORKDIR /src
COPY scripts/install_deps.sh scripts/install_deps.sh
RUN bash scripts/install_deps.sh && rm -rf /var/lib/apt/lists/*
COPY . .
RUN cmake -S . -B /build -G Ninja -DCMAKE_BUILD_TYPE=Release -DSKELSEG_BUILD_TESTS=OFF -DSKELSEG_BUILD_BENCH=OFF \
 && cmake --build /build --parallel \
 && install -m 0755 /build/skelseg /build/skelsegd /usr/local/bin/ \
 && rm -rf /build
ENTRYPOINT ["skelseg"]
CMD ["--help"]
