#!/usr/bin/env bash
# Installs what hjc needs to build and test, from Debian 12 packages only.
# Run as root (or with sudo). Safe to run again: apt skips what is there.
set -euo pipefail

packages=(
  build-essential cmake ninja-build pkg-config   # toolchain
  libfmt-dev                                     # formatting (fmt 9)
  tao-pegtl-dev                                  # spec grammar (PEGTL 3.2.7)
  libeigen3-dev                                  # vectors/matrices in the API
  libcli11-dev                                   # command line
  nlohmann-json3-dev                             # plan JSON, eval --json
  libhdf5-dev                                    # value-function files (serial HDF5: builds without MPI)
  libopenmpi-dev openmpi-bin                     # distributed solves: mpirun -n P hjc compile (Open MPI)
  libhdf5-openmpi-dev                            # ... and their value files, written collectively (parallel HDF5)
  libgtest-dev libgmock-dev                      # tests
  libbenchmark-dev                               # benchmarks
  python3-h5py                                   # tests read outputs as a user would
  libplplot-dev plplot-driver-cairo              # hjc plot: PLplot and its PNG/SVG/PDF (cairo) drivers
  pybind11-dev python3-pybind11 python3-dev      # the Python module hjc (python/)
  python3-numpy                                  # its arrays
  python3-pytest python3-matplotlib              # its tests and the python/README.md example
  time                                           # scripts/bench.sh: wall time and peak memory of each run
  procps                                         # tests/mpi/: pgrep and kill find and signal the ranks
)

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  SUDO=""
  [ "$(id -u)" -eq 0 ] || SUDO="sudo"
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi
