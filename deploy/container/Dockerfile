# cefc in a container, from its Debian package: Debian 12, apt only, no compiler, no
# source tree. The build context is a folder holding cefc_<version>_<arch>.deb (`make
# package` writes it to build/packages/):
#   podman: deploy/container/build-image.sh [BUILD_DIR]  (local Debian base from
#           mmdebstrap, no registry; makes the package; cached by its contents)
#   docker: make package && docker build -f deploy/container/Dockerfile -t cefc build/packages
#   podman|docker run --rm cefc --help                   (entrypoint: cefc-agent)
# apt resolves the package's Depends (Cyclone with its DDS Security plugins, spdlog, fmt,
# yaml-cpp, libssl3, computed by dpkg-shlibdeps) from Debian's archive; Recommends
# (matplotlib) are left out: containers record, figures are made where results are
# collected. DDS configs, a run's scenario and keystores are mounted at run time, never
# baked in. User: cefc, uid 990.
ARG BASE=debian:12-slim
FROM ${BASE}
ARG DEBIAN_FRONTEND=noninteractive
COPY cefc_*.deb /tmp/pkg/
RUN apt-get update \
 && apt-get install -y --no-install-recommends /tmp/pkg/cefc_*.deb \
 && rm -rf /tmp/pkg /var/lib/apt/lists/* /var/cache/apt/*.bin /var/log/apt /var/log/dpkg.log
# `podman kube play` adds no default PATH.
ENV PATH=/usr/local/sbin:/usr/local/bin:/usr/sbin:/usr/bin:/sbin:/bin
RUN useradd --system --uid 990 --home-dir /var/lib/cefc --create-home cefc
USER cefc
WORKDIR /var/lib/cefc
ENTRYPOINT ["/usr/bin/cefc-agent"]
CMD ["--help"]
