"""What computed a run (hsl.experiments.provenance): kept in its record, compared when a run
trained again is not the run of its record."""

from __future__ import annotations

from importlib.metadata import version

from hsl.experiments import provenance

CPUINFO = """processor\t: 0
vendor_id\t: AuthenticAMD
flags\t\t: fpu vme sse4_1 sse4_2 avx avx2 fma bmi2 avx512f avx512_bf16 sha_ni
processor\t: 1
flags\t\t: fpu avx
"""


def test_the_platform_names_the_packages_and_the_vector_instructions(tmp_path):
    info = tmp_path / "cpuinfo"
    info.write_text(CPUINFO)
    got = provenance.platform(info)
    assert got["numpy"] == version("numpy") and got["mujoco"] == version("mujoco")
    # the first processor's kernel-choosing flags, the rest left out
    assert got["simd"] == "avx avx2 avx512_bf16 avx512f fma sse4_1 sse4_2"
    assert provenance.platform(tmp_path / "none")["simd"] == ""


def test_differences_name_what_changed():
    a = {"jax": "0.10.1", "numpy": "2.4.6", "simd": "avx avx512f"}
    b = {"jax": "0.10.2", "numpy": "2.4.6", "simd": "avx"}
    assert provenance.differences(a, b) == "jax 0.10.1, now 0.10.2; simd avx avx512f, now avx"
    assert provenance.differences(a, dict(a)) == ""
    assert provenance.differences(None, b) == "the record does not say what computed it"
