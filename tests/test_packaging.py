"""The grammar and encodings reach a wheel and are found there the same way as in a checkout."""

from __future__ import annotations

import subprocess
import sys
import zipfile

from conftest import ROOT


def test_wheel_carries_grammar_and_encodings(tmp_path):
    subprocess.run(
        [
            sys.executable,
            "-m",
            "pip",
            "wheel",
            "--no-deps",
            "--no-build-isolation",
            "-q",
            "-w",
            str(tmp_path),
            str(ROOT),
        ],
        check=True,
        capture_output=True,
        timeout=300,
    )
    wheel = next(tmp_path.glob("mmapf_ql-*.whl"))
    names = zipfile.ZipFile(wheel).namelist()
    for required in ("mmapf_ql/_data/encodings/mmapf.lp", "mmapf_ql/_data/encodings/queries.lp"):
        assert required in names
    assert any(n.startswith("mmapf_ql/_data/grammar/") and n.endswith(".lark") for n in names)
    unpacked = tmp_path / "site"
    zipfile.ZipFile(wheel).extractall(unpacked)
    probe = "from mmapf_ql.resources import data_dir; import mmapf_ql;print(data_dir('encodings'))"
    out = subprocess.run(
        [sys.executable, "-c", probe],
        cwd=tmp_path,
        capture_output=True,
        text=True,
        env={"PYTHONPATH": str(unpacked)},
        check=True,
    ).stdout.strip()
    assert out == str(unpacked / "mmapf_ql" / "_data" / "encodings")
