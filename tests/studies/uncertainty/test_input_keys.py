"""The config keys that may be uncertain: every fixed input, and each device's parameters by its type,
an oversize device's included."""

from __future__ import annotations

from cavefrag.studies.uncertainty.input_keys import (
    FIXED_INPUTS,
    allowed_keys,
    device_label,
    devices_by_name,
)


def test_an_oversize_device_is_a_device_of_the_circuit(base):
    names = list(devices_by_name(base["circuit"]["devices"]))
    assert names == ["grizzly", "rock_breaker", "ore_pass", "gyratory", "conveyors", "stockpile"]


def test_allowed_keys_are_the_fixed_inputs_and_each_devices_parameters_by_type(base):
    keys = allowed_keys(base)
    assert keys[: len(FIXED_INPUTS)] == list(FIXED_INPUTS)
    assert keys[len(FIXED_INPUTS) :] == [
        "circuit.grizzly.d50c_m",
        "circuit.rock_breaker.k1_m",
        "circuit.rock_breaker.k2_m",
        "circuit.rock_breaker.t10_pct",
        "circuit.gyratory.k1_m",
        "circuit.gyratory.k2_m",
        "circuit.gyratory.t10_pct",
    ]  # a bin, a transfer and a stockpile have no uncertain parameter


def test_a_device_input_is_labelled_by_its_device_and_unit():
    assert device_label("circuit.gyratory.k1_m") == "gyratory K1 (m)"
    assert device_label("circuit.grizzly.d50c_m") == "grizzly d50c (m)"
