#!/usr/bin/env bash
# The dependency directions of DESIGN.md, checked on the includes:
# pipeline/ knows nothing of hardware, the daemon or the config; drivers/ never
# include pipeline/ or daemon/; the simulated bench stays independent of the
# pipeline (it is the ground truth the pipeline is measured against).
# horizon/json/ (json/, the bounded JSON parser) may be included from every
# part, pipeline and config too, because it depends on nlohmann-json alone.
set -euo pipefail
root=${1:?usage: check_include_rules.sh SOURCE_DIR}
status=0

forbid() {  # forbid DIR PATTERN WHY
  local hits
  hits=$(grep -rnE "#include\s*[<\"]$2" "$root/$1" --include='*.cpp' --include='*.hpp' || true)
  if [ -n "$hits" ]; then
    echo "$1 must not include $2 ($3):"
    echo "$hits"
    status=1
  fi
}

forbid pipeline 'horizon/(drivers|daemon|config|common)/' "pipeline is pure"
forbid pipeline '(spdlog|httplib|gpiod|libusb|libcamera|systemd)' "pipeline is pure"
forbid drivers 'horizon/(pipeline|daemon)/' "drivers never depend on pipeline or daemon"
forbid config 'horizon/(pipeline|drivers|daemon)/' "config depends on nothing else"
forbid json 'horizon/(common|config|pipeline|rig|drivers|sim|daemon|client|tools)/' \
  "json depends on nlohmann-json only"
forbid json '(opencv2|spdlog|httplib|gpiod|libusb|libcamera|systemd|openssl)' \
  "json depends on nlohmann-json only"
[ $status -eq 0 ] && echo "include rules hold"
exit $status
