# Shared by run.sh and test.sh: install the missing Debian packages (once), configure and build.
# A second run skips what is done: dpkg is asked before apt-get, cmake and ccache rebuild only
# what changed.

IRSIM_PACKAGES=(
  build-essential cmake pkg-config ccache
  libeigen3-dev libfcl-dev libsqlite3-dev nlohmann-json3-dev libstb-dev
  libimgui-dev libglfw3-dev libosmesa6-dev libgl-dev
  libsodium-dev libcairo2-dev zlib1g-dev libnifti2-dev
  libpq-dev postgresql-15
  libgtest-dev libgmock-dev libbenchmark-dev
  admesh xvfb
)

irsim_install_packages() {
  local missing=()
  for p in "${IRSIM_PACKAGES[@]}"; do
    dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
  done
  if ((${#missing[@]})); then
    echo "Installing Debian packages: ${missing[*]}"
    local sudo=""
    [[ $(id -u) -ne 0 ]] && sudo="sudo"
    $sudo apt-get update -qq
    DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq --no-install-recommends "${missing[@]}"
  fi
}

# irsim_setup [TARGET...]: the packages, the configured build tree, then the named targets (run.sh:
# only irsim, what it runs) or, with none, everything (test.sh: the tests and benchmarks too)
irsim_setup() {
  irsim_install_packages
  # ccache keeps its default cache (~/.cache/ccache), shared by every clone on the machine; paths
  # under the checkout are hashed relative to it, so a fresh clone elsewhere hits what one built
  export CCACHE_BASEDIR="${CCACHE_BASEDIR:-$PWD}" CCACHE_NOHASHDIR=1
  local jobs
  jobs=$(nproc 2>/dev/null || echo 2)
  if [[ ! -f build/CMakeCache.txt ]]; then
    cmake -S . -B build -DCMAKE_BUILD_TYPE=Release
  fi
  local targets=()
  for t in "$@"; do targets+=(--target "$t"); done
  cmake --build build -j"$jobs" "${targets[@]}"
}
