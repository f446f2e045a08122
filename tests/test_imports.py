"""What ``import hydrofem`` loads: not the report layer, not the fit stack (both on first use)."""

import subprocess
import sys


def test_package_import_leaves_the_report_and_fit_layers_unloaded():
    code = ("import sys, hydrofem; "
            "assert 'hydrofem.report' not in sys.modules; "
            "assert 'hydrofem.fit' not in sys.modules; "
            "assert 'scipy.stats' not in sys.modules; f = hydrofem.fit_spectrum; "
            "assert 'hydrofem.fit' in sys.modules and callable(f)")
    subprocess.run([sys.executable, "-c", code], check=True)
