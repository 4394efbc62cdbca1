# cefc in a container: Debian 12, apt packages only, built with CMake.
#   podman: deploy/container/build-image.sh   (local Debian base from mmdebstrap, no
#           registry; cached by a hash of the sources; prints the image tag)
#   docker build -f deploy/container/Dockerfile -t cefc .   (from the repo root; bases
#           debian:12 and debian:12-slim from Docker Hub)
#   podman|docker run --rm cefc --help                       (entrypoint: cefc-agent)
# The build context is the repo root filtered by .containerignore (a whitelist of the
# source folders). The runtime image holds cefc-agent, cefc-plant, cefc-dds-config and
# cefc, the scenarios, and only the libraries they link (plus Cyclone's DDS Security
# plugins, which libddsc0debian ships, and libssl3 they load). DDS configs, scenarios of
# a run and keystores are mounted at run time, never baked in. User: cefc, uid 990.
ARG BUILD_BASE=debian:12
ARG RUNTIME_BASE=debian:12-slim
FROM ${BUILD_BASE} AS build
ARG DEBIAN_FRONTEND=noninteractive
RUN apt-get update \
 && apt-get install -y --no-install-recommends \
      build-essential cmake make pkg-config \
      cyclonedds-dev cyclonedds-tools libeigen3-dev libspdlog-dev libfmt-dev \
      libyaml-cpp-dev nlohmann-json3-dev libcli11-dev libssl-dev \
 && rm -rf /var/lib/apt/lists/*
WORKDIR /src
COPY . /src
# Tests and benchmarks stay out of the image; `make test` runs them on the build host.
RUN cmake -S /src -B /build -DCMAKE_BUILD_TYPE=Release -DCEFC_BUILD_TESTS=OFF \
      -DCEFC_BUILD_BENCH=OFF -DCEFC_WERROR=ON \
 && cmake --build /build -j"$(nproc)" --target cefc-agent cefc-plant cefc-dds-config cefc \
 && install -m 0755 /build/agent/cefc-agent /build/plant/cefc-plant \
      /build/dds/cefc-dds-config /build/tools/cefc /usr/local/bin/ \
 && strip /usr/local/bin/cefc*

FROM ${RUNTIME_BASE} AS runtime
ARG DEBIAN_FRONTEND=noninteractive
# The shared libraries the four binaries link (ldd on Debian 12): Cyclone (pulls
# iceoryx and libacl), spdlog, fmt, yaml-cpp; libssl3 for the security plugins.
RUN apt-get update \
 && apt-get install -y --no-install-recommends \
      libddsc0debian libspdlog1.10 libfmt9 libyaml-cpp0.7 libssl3 \
 && rm -rf /var/lib/apt/lists/* /var/cache/apt/*.bin /var/log/apt /var/log/dpkg.log
COPY --from=build /usr/local/bin/ /usr/local/bin/
COPY scenarios/ /usr/share/cefc/scenarios/
RUN useradd --system --uid 990 --home-dir /var/lib/cefc --create-home cefc
USER cefc
WORKDIR /var/lib/cefc
ENTRYPOINT ["/usr/local/bin/cefc-agent"]
CMD ["--help"]
