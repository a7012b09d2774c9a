# Shared settings of the LAMMPS peer (sourced by tools/lammps.sh and bin/lmp).
LAMMPS_PYPI_VERSION="2025.7.22.4.0"     # = LAMMPS stable 22 Jul 2025, update 4
LAMMPS_WHEEL_NAME="lammps-${LAMMPS_PYPI_VERSION}-py2.py3-none-manylinux_2_27_x86_64.manylinux_2_28_x86_64.whl"
LAMMPS_WHEEL_SHA256="d41e4a016cfcf23031af507b0bddaa21e72c5b9a8516e3e9c73d9ad6dfadd6f1"
LAMMPS_HOME="${YADE_EXT_CACHE:-/var/cache/yade_ext}/lammps-${LAMMPS_PYPI_VERSION}"
LAMMPS_WHEEL="$LAMMPS_HOME/$LAMMPS_WHEEL_NAME"
LAMMPS_LMP="$LAMMPS_HOME/root/lammps/lmp"
