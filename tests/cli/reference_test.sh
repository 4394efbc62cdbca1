#!/usr/bin/env bash
# reference_test.sh PAGE CEFC AGENT PLANT NETEM DDS_CONFIG: fails when PAGE (the committed
# docs/reference/cli.md) differs from what cli_reference.sh makes of the programs' --help;
# with CEFC_REGENERATE_DOCS=1 it rewrites PAGE first.
set -euo pipefail
page=$1; shift
here=$(cd "$(dirname "$0")" && pwd)
tmp=$(mktemp)
trap 'rm -f "$tmp"' EXIT
bash "$here/cli_reference.sh" "$@" > "$tmp"
if [[ ${CEFC_REGENERATE_DOCS:-} == 1 ]]; then
  mkdir -p "$(dirname "$page")"
  cp "$tmp" "$page"
fi
if ! diff -u "$page" "$tmp"; then
  echo "FAIL: $page is not the programs' --help: CEFC_REGENERATE_DOCS=1 ctest --test-dir build -R cli.reference" >&2
  exit 1
fi
