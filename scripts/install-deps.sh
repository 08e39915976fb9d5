#!/usr/bin/env bash
# Installs the Debian packages latentmap builds with; does nothing when all are present.
# ocl-icd-opencl-dev: Debian's oneDNN is built with the OpenCL GPU runtime, so its CMake config
# asks for OpenCL; libdnnl-dev only recommends it, and recommends are not installed here.
# libexpat1-dev: the tests parse every SVG figure with expat (a well-formedness check).
set -euo pipefail
packages=(build-essential cmake pkg-config git ccache
          libeigen3-dev libdnnl-dev ocl-icd-opencl-dev libopencv-dev libosmesa6-dev libpng-dev zlib1g-dev
          catch2 libfreetype-dev fonts-dejavu-core nlohmann-json3-dev libcli11-dev libssl-dev libexpat1-dev clang-format)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  echo "installing: ${missing[*]}"
  sudo_cmd=""
  [ "$(id -u)" -ne 0 ] && sudo_cmd="sudo"
  $sudo_cmd apt-get update -q
  DEBIAN_FRONTEND=noninteractive $sudo_cmd apt-get install -y -q --no-install-recommends "${missing[@]}"
fi
