# cefc in a container: Debian 12, apt packages only, built with CMake.
#   docker build -f deploy/container/Dockerfile -t cefc .        (from the repo root)
#   docker run --rm cefc --help                                   (entrypoint: cefc-agent)
# The runtime image holds cefc-agent, cefc-plant, cefc-dds-config and cefc; the DDS
# config is mounted at run time (deploy/container/compose.yaml), never baked in.
FROM debian:12 AS build
ARG DEBIAN_FRONTEND=noninteractive
RUN apt-get update \
 && apt-get install -y --no-install-recommends \
      build-essential cmake make git pkg-config ca-certificates \
      cyclonedds-dev cyclonedds-tools libeigen3-dev libspdlog-dev libfmt-dev \
      libyaml-cpp-dev nlohmann-json3-dev libcli11-dev \
 && rm -rf /var/lib/apt/lists/*
WORKDIR /src
COPY . /src
# Tests and benchmarks stay out of the image; CI runs them on the build host.
RUN cmake -S /src -B /build -DCMAKE_BUILD_TYPE=Release -DCEFC_BUILD_TESTS=OFF \
      -DCEFC_BUILD_BENCH=OFF -DCEFC_WERROR=ON \
 && cmake --build /build -j"$(nproc)" --target cefc-agent cefc-plant cefc-dds-config cefc \
 && install -m 0755 /build/agent/cefc-agent /build/plant/cefc-plant \
      /build/dds/cefc-dds-config /build/tools/cefc /usr/local/bin/

FROM debian:12-slim
ARG DEBIAN_FRONTEND=noninteractive
# The shared libraries cefc-agent links (ldd on Debian 12): Cyclone (with iceoryx and
# OpenSSL for SHM and security), spdlog, fmt, yaml-cpp.
RUN apt-get update \
 && apt-get install -y --no-install-recommends \
      libddsc0debian libspdlog1.10 libfmt9 libyaml-cpp0.7 libssl3 iproute2 \
 && rm -rf /var/lib/apt/lists/*
COPY --from=build /usr/local/bin/ /usr/local/bin/
COPY scenarios/ /usr/share/cefc/scenarios/
RUN useradd --system --home-dir /var/lib/cefc --create-home cefc
USER cefc
WORKDIR /var/lib/cefc
ENTRYPOINT ["/usr/local/bin/cefc-agent"]
CMD ["--help"]
