#!/usr/bin/env bash
# Ensure the system packages clbl needs: Debian's PoCL OpenCL driver (the PyPI
# wheel of PoCL crashes on some AVX-512 CPUs, see README), glslangValidator (GLSL and
# HLSL export), Mesa's lavapipe Vulkan driver (wgpu validates and runs the WGSL and
# HLSL exports on it) and Chromium (headless, for the test of the report's WebGL viewer).
# Installs them with apt-get when missing and allowed (root on Debian);
# otherwise prints the one command to run and fails.
set -euo pipefail
missing=()
[[ -f /etc/OpenCL/vendors/pocl.icd ]] || missing+=(pocl-opencl-icd)
command -v glslangValidator >/dev/null 2>&1 || missing+=(glslang-tools)
command -v chromium >/dev/null 2>&1 || missing+=(chromium)  # the report viewer's test
compgen -G '/usr/share/vulkan/icd.d/lvp_icd.*.json' >/dev/null || missing+=(mesa-vulkan-drivers)
((${#missing[@]} == 0)) && exit 0
if [[ $(id -u) == 0 ]] && command -v apt-get >/dev/null 2>&1; then
    echo "installing system packages: ${missing[*]}"
    export DEBIAN_FRONTEND=noninteractive
    apt-get update -qq
    apt-get install -y -qq "${missing[@]}" >/dev/null
    exit 0
fi
echo "clbl needs system packages that are not installed. Run:" >&2
echo "    sudo apt-get install ${missing[*]}" >&2
exit 1
