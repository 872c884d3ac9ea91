"""What every output records about its making (mlpcpg.provenance)."""

from __future__ import annotations

import platform

import torch

from mlpcpg.provenance import PROVENANCE_KEYS, arithmetic, arithmetic_changes, cpu_model, provenance


def test_a_record_names_the_arithmetic_it_was_computed_with(monkeypatch):
    monkeypatch.setenv("ATEN_CPU_CAPABILITY", "default")
    record = provenance({"x": 1}, 3)
    assert {"config", "seed", *PROVENANCE_KEYS} - set(record) == {"wall_time_s",
                                                                 "resumed_under_other_arithmetic"}
    numbers = record["arithmetic"]
    assert numbers["cpu_capability"] == torch.backends.cpu.get_cpu_capability()
    assert numbers["torch"] == torch.__version__ and numbers["threads"] == torch.get_num_threads()
    assert numbers["numpy"][0].isdigit() and numbers["pybullet"][0].isdigit()
    assert numbers["cpu_model"] and numbers["isa_variables"] == {"ATEN_CPU_CAPABILITY": "default"}
    assert arithmetic_changes(numbers, arithmetic()) == []


def test_the_cpu_model_is_read_from_cpuinfo_else_from_platform(tmp_path):
    cpuinfo = tmp_path / "cpuinfo"
    cpuinfo.write_text("processor\t: 0\nmodel name\t: AMD EPYC 7B13\nflags\t: avx2\n")
    assert cpu_model(cpuinfo) == "AMD EPYC 7B13"
    assert cpu_model(tmp_path / "absent") == (platform.processor() or "unknown")


def test_changes_of_arithmetic_name_each_field():
    before = {"cpu_capability": "AVX2", "torch": "2.13.0+cpu", "threads": 1}
    after = {"cpu_capability": "AVX512", "torch": "2.13.0+cpu", "threads": 1, "numpy": "2.2"}
    assert arithmetic_changes(before, after) == ["cpu_capability: AVX2 -> AVX512",
                                                 "numpy: None -> 2.2"]
