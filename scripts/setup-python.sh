#!/usr/bin/env bash
# Creates .venv at the repository root with the real FMI tools of the interop tests in
# tests/interop/ (all pinned): fmpy (FMI importer, SSP runner and the SSP 1.0 schemas),
# libcosimpy (libcosim, the Open Simulation Platform's master), lxml (schema validation),
# pytest, and pysoem (SOEM, the open-source EtherCAT MainDevice, for the EtherCAT interop
# test over veth, runtime/tests/ethercat_pysoem.rs). Idempotent: a venv that already has
# these versions is kept.
# OMSimulator is not installed: PyPI has only its source distribution, which does not
# build here (docs/INTEROP.md).
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
venv="$root/.venv"
python="${PYTHON:-python3}"
pins=(fmpy==0.3.32 libcosimpy==0.0.6 lxml==6.2.1 pytest==8.3.5 lark==1.3.1 pysoem==1.1.13)
if [ ! -x "$venv/bin/python" ]; then
    "$python" -m venv "$venv"
fi
# pip freeze spells some names in capitals (FMPy): compare without case.
installed=$("$venv/bin/python" -m pip freeze --disable-pip-version-check 2>/dev/null \
    | grep -ciFx -f <(printf '%s\n' "${pins[@]}") || true)
if [ "$installed" != "${#pins[@]}" ]; then
    "$venv/bin/python" -m pip install --quiet --disable-pip-version-check "${pins[@]}"
fi
"$venv/bin/python" -c "
import fmpy, libcosimpy.__about__ as cosim, lxml.etree, pytest, pysoem
print('fmpy', fmpy.__version__, '| libcosimpy', cosim.__version__, '| lxml',
      lxml.etree.__version__, '| pytest', pytest.__version__, '| pysoem', pysoem.__version__,
      'in', '$venv')"
