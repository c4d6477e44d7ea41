"""The package installs into a virtual environment that sees the system packages, without network
(pip --no-deps --no-build-isolation --no-index), and works from there: import, the figure and
table commands on the committed fixture."""
import os
import re
import shutil
import subprocess
import venv

import pytest

from conftest import ANALYSIS, FIXTURE, SOURCE


@pytest.fixture(scope="module")
def installed(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("package")
    # A copy of the sources, so that the build leaves nothing in the source tree.
    src = tmp / "src"
    os.makedirs(src)
    shutil.copy(os.path.join(ANALYSIS, "pyproject.toml"), src)
    shutil.copytree(os.path.join(ANALYSIS, "uavsec_analysis"), src / "uavsec_analysis",
                    ignore=shutil.ignore_patterns("__pycache__"))
    env_dir = tmp / "venv"
    venv.EnvBuilder(system_site_packages=True, with_pip=True).create(env_dir)
    pip = subprocess.run([str(env_dir / "bin" / "python"), "-m", "pip", "install", "--quiet", "--no-deps",
                          "--no-build-isolation", "--no-index", str(src)], capture_output=True, text=True)
    assert pip.returncode == 0, pip.stderr
    return env_dir


def test_the_installed_package_is_imported_from_the_venv(installed):
    out = subprocess.run([str(installed / "bin" / "python"), "-c",
                          "import uavsec_analysis, uavsec_analysis.figures as f; print(uavsec_analysis.__file__);"
                          "print(uavsec_analysis.__version__); import importlib.metadata as m; print(m.version('uavsec-analysis'));"
                          "print(type(uavsec_analysis.summary_frame("
                          f"{FIXTURE!r})).__name__)"],
                         capture_output=True, text=True, cwd=str(installed))
    assert out.returncode == 0, out.stderr
    path, version, metadata_version, frame = out.stdout.split()
    assert path.startswith(str(installed / "lib"))
    assert frame == "DataFrame"
    with open(os.path.join(SOURCE, "CMakeLists.txt")) as f:
        project_version = re.search(r"project\(uavsec VERSION ([0-9.]+)", f.read()).group(1)
    assert version == metadata_version == project_version


def test_the_installed_commands_draw_and_check(installed, tmp_path):
    figures = subprocess.run([str(installed / "bin" / "uavsec-figures"), FIXTURE, "--out", str(tmp_path),
                              "--format", "png", "--only", "fig3c_ee_versus_t"], capture_output=True, text=True)
    assert figures.returncode == 0, figures.stderr
    assert figures.stderr == ""
    assert figures.stdout.split() == [str(tmp_path / "fig3c_ee_versus_t.png")]
    for p in figures.stdout.split():
        with open(p, "rb") as f:
            assert f.read(8) == b"\x89PNG\r\n\x1a\n"
    readme = tmp_path / "README.md"
    readme.write_text("<!-- table: kappa-gain -->\n<!-- /table -->\n")
    tables = subprocess.run([str(installed / "bin" / "uavsec-tables"), "--results", str(tmp_path), "--readme",
                             str(readme), "--check"], capture_output=True, text=True)
    assert tables.returncode == 0, tables.stderr  # kappa.h5 is absent: the table is left as it is, and named
    assert "tables: left as is: kappa-gain" in tables.stderr
