"""Config input text and resource limits: every bad input is one safe ConfigError line.

Covers the file (UTF-8, nesting, size, regular file), the echo of user text in messages
(quoted, control characters escaped, truncated), ``--set`` items with control characters,
``a:b:1`` ranges, the smallest rtol scipy applies, and the output-sample limit.
"""

from __future__ import annotations

import math
import os
import sys
import warnings

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from rotcyl.cli import main
from rotcyl.cli.ranges import parse_range
from rotcyl.config.parameters import build_config, load_config, preset_config, to_toml
from rotcyl.errors import ConfigError
from rotcyl.results import sample_times

PAPER = 'preset = "paper"\n'


def _message(call, *args) -> str:
    with pytest.raises(ConfigError) as info:
        call(*args)
    return str(info.value)


def _is_safe_line(message: str, limit: int = 300) -> bool:
    """One line, bounded, no raw control character (ESC, CR, NUL, ...)."""
    return len(message) <= limit and all(ch.isprintable() for ch in message)


# --------------------------------------------------------------------------- the file


def test_non_utf8_config_names_file_line_and_column(tmp_path):
    path = tmp_path / "latin1.toml"
    path.write_bytes(b'preset = "paper"\n# caf\xe9 au lait\n')
    message = _message(load_config, path)
    assert _is_safe_line(message)
    assert "latin1.toml" in message and "not UTF-8" in message
    # 'c' 'a' 'f' precede the byte on line 2 after '# ': column 6, offset 17 + 5 = 22
    assert "byte 0xe9 at line 2, column 6 (byte offset 22)" in message


def test_non_utf8_column_counts_characters(tmp_path):
    path = tmp_path / "c.toml"
    path.write_bytes('preset = "paper"\n# é'.encode() + b"\xff\n")
    message = _message(load_config, path)
    # '#', ' ', 'é' (two bytes) come first: the bad byte is the 4th character of line 2
    assert "byte 0xff at line 2, column 4" in message


@pytest.mark.parametrize(
    "text",
    [
        "a = " + "[" * 10000,
        "a = " + "{b = " * 5000,
        PAPER + "[simulation]\nmodel = " + "[" * 10000 + "]" * 10000,
    ],
    ids=["arrays", "inline-tables", "closed-arrays"],
)
def test_deeply_nested_toml_is_a_config_error(tmp_path, text):
    path = tmp_path / "deep.toml"
    path.write_text(text, encoding="utf-8")
    message = _message(load_config, path)
    assert _is_safe_line(message) and "nested too deeply" in message and "deep.toml" in message


def test_deeply_nested_set_value_is_a_config_error():
    message = _message(load_config, None, ["simulation.model=" + "[" * 10000])
    assert _is_safe_line(message) and "nested too deeply" in message


def test_integer_beyond_python_digit_limit_is_a_config_error(tmp_path):
    path = tmp_path / "long.toml"
    path.write_text(PAPER + "[geometry]\nstroke = " + "9" * 5000 + "\n", encoding="utf-8")
    assert "4300 digits" in _message(load_config, path)
    assert "4300 digits" in _message(load_config, None, ["geometry.stroke=" + "9" * 5000])


def test_integer_beyond_the_largest_float_is_out_of_range():
    message = _message(load_config, None, ["geometry.stroke=" + "9" * 400])
    assert _is_safe_line(message) and "geometry.stroke" in message and "out of range" in message


def test_config_file_size_is_capped_at_one_mebibyte(tmp_path):
    cap = 1 << 20  # rotcyl.config.text.MAX_CONFIG_BYTES
    path = tmp_path / "c.toml"
    header = PAPER.encode() + b"#"
    path.write_bytes(header + b"x" * (cap - len(header) - 1) + b"\n")
    assert path.stat().st_size == cap
    assert load_config(path).preset == "paper"  # exactly 1 MiB is read
    path.write_bytes(header + b"x" * (cap - len(header)) + b"\n")
    message = _message(load_config, path)
    assert _is_safe_line(message)
    assert f"has {cap + 1} bytes" in message and "at most 1048576 bytes (1 MiB)" in message


@pytest.mark.skipif(not os.path.exists("/dev/zero"), reason="no /dev/zero")
def test_dev_zero_is_refused_without_reading():
    message = _message(load_config, "/dev/zero")
    assert message.startswith("CONFIG '/dev/zero' is a character device: allowed is a regular")


def test_directory_is_refused(tmp_path):
    assert "is a directory" in _message(load_config, tmp_path)


@pytest.mark.skipif(not hasattr(os, "mkfifo"), reason="no named pipes")
def test_named_pipe_is_refused_without_waiting(tmp_path):
    fifo = tmp_path / "pipe.toml"
    os.mkfifo(fifo)
    assert "is a pipe" in _message(load_config, fifo)  # no writer: a plain open would block


def test_unreadable_path_names_are_quoted(tmp_path):
    message = _message(load_config, tmp_path / "no\x1b[31mfile\n.toml")
    assert _is_safe_line(message) and "cannot be read" in message and "\\x1b" in message
    assert "NUL" in _message(load_config, "bad\x00name.toml")


@pytest.mark.parametrize(
    "content",
    [b'preset = "paper"\n# caf\xe9\n', b"a = " + b"[" * 10000, None],
    ids=["latin1", "deep", "dev-zero"],
)
def test_cli_exit_2_one_line(tmp_path, capsys, content):
    if content is None:
        if not os.path.exists("/dev/zero"):
            pytest.skip("no /dev/zero")
        config = "/dev/zero"
    else:
        config = str(tmp_path / "c.toml")
        (tmp_path / "c.toml").write_bytes(content)
    code = main(["simulate", config, "--out", str(tmp_path / "out")])
    err = capsys.readouterr().err
    assert code == 2
    assert err.startswith("rotcyl: error: CONFIG") and err.count("\n") == 1
    assert not (tmp_path / "out").exists()


# --------------------------------------------------------------------------- user text in messages


@pytest.mark.parametrize(
    ("text", "overrides", "needles"),
    [
        (PAPER + '[simulation]\nmodel = "' + "x" * 10**6 + '"\n', [], ["simulation.model", "…"]),
        (PAPER, ["simulation.model=" + "y" * 10**6], ["simulation.model", "1000000 characters"]),
        (PAPER + '[simulation]\n"bad\\nkey\\u001b[31m" = 1\n', [], ["simulation.'bad\\nkey\\x1b"]),
        (PAPER + '"top\\u001b[2J" = 1\n', [], ["unknown key 'top\\x1b[2J'"]),
        ('preset = "' + "p" * 10**5 + '\\u001b"\n', [], ["preset = 'ppp", "is unknown"]),
        (PAPER + "[geometry]\nstroke = [" + "1, " * 10**5 + "]\n", [], ["geometry.stroke", "…"]),
        (PAPER + '[initial]\nsprings = "a\\u0007\\r\\u009b"\n', [], ["'a\\x07\\r\\x9b'"]),
        (PAPER + "[mass]\npiston_mass = '" + "z" * 5000 + "'\n", [], ["wrong type (str 'zzz"]),
    ],
    ids=[
        "1MB-value",
        "1MB-set",
        "newline-esc-key",
        "esc-top-key",
        "long-preset",
        "long-list",
        "bell-cr-csi",
        "long-wrong-type",
    ],
)
def test_echoed_user_text_is_quoted_escaped_and_cut(tmp_path, text, overrides, needles):
    path = tmp_path / "c.toml"
    path.write_text(text, encoding="utf-8")
    message = _message(load_config, path, overrides)
    assert _is_safe_line(message), message[:400]
    for needle in needles:
        assert needle in message, (needle, message)


def test_set_with_a_newline_is_refused_not_truncated():
    # the text after the newline used to be parsed as a second TOML statement and dropped
    message = _message(load_config, None, ["initial.omega_block=30\nsimulation.t_end=5"])
    assert _is_safe_line(message)
    assert "control character '\\n' at position 22" in message and "one override per value" in message


@pytest.mark.parametrize(
    "item",
    [
        "initial.omega_block=30\r",
        "initial.omega\x1b[31m_block=30",
        "initial.omega_block=\t30",
        "simulation.model=rig\x00id",
        "simulation.model=rigid\x7f",
        "simulation.model=rigid\u2028",
    ],
)
def test_set_with_control_characters_is_refused(item):
    message = _message(build_config, {"preset": "paper"}, [item])
    assert _is_safe_line(message) and "control character" in message


# --------------------------------------------------------------------------- ranges


def test_range_of_one_value_needs_equal_ends():
    with pytest.raises(ConfigError) as info:
        parse_range("10:20:1", "--speeds", "block speeds in rad/s", "20:150:10", minimum_count=1)
    message = str(info.value)
    assert message == (
        "--speeds '10:20:1' is invalid: a:b:1 needs a = b (one value); "
        "use 10:10:1 for that one value, or n >= 2"
    )
    single = parse_range("10:10:1", "--speeds", "x", "1:2:2", minimum_count=1)
    np.testing.assert_array_equal(single, [10.0])
    np.testing.assert_array_equal(parse_range("10:20:2", "--speeds", "x", "1:2:2"), [10.0, 20.0])


def test_range_echo_is_cut():
    with pytest.raises(ConfigError) as info:
        parse_range("1:2:" + "x" * 10**5, "--speeds", "x", "1:2:2")
    assert _is_safe_line(str(info.value))


# --------------------------------------------------------------------------- solver tolerance


def test_rtol_floor_is_the_one_scipy_applies():
    floor = 100.0 * sys.float_info.epsilon  # scipy.integrate._ivp.common.validate_tol

    def decay(t, y):
        return -y

    with warnings.catch_warnings():
        warnings.simplefilter("error")
        solve_ivp(decay, (0.0, 0.1), [1.0], rtol=floor)  # applied as given: no warning
    with pytest.warns(UserWarning, match="rtol"):
        solve_ivp(decay, (0.0, 0.1), [1.0], rtol=math.nextafter(floor, 0.0))  # clamped
    assert preset_config("paper", [f"simulation.rtol={floor!r}"]).simulation.rtol == floor
    for below in (math.nextafter(floor, 0.0), 1e-16, 1e-300):
        message = _message(preset_config, "paper", [f"simulation.rtol={below!r}"])
        assert "simulation.rtol" in message and ">= 2.220446049250313e-14" in message


def test_atol_is_applied_as_given_by_scipy():
    # scipy clamps rtol only; any atol > 0 is used as it is, so no floor is needed there
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        solve_ivp(lambda t, y: -y, (0.0, 0.1), [1.0], rtol=1e-3, atol=1e-300)
    assert preset_config("paper", ["simulation.atol=1e-300"]).simulation.atol == 1e-300
    assert "simulation.atol" in _message(preset_config, "paper", ["simulation.atol=0"])


# --------------------------------------------------------------------------- output samples


@pytest.mark.parametrize(
    ("t_end", "dt"), [(0.3, 0.1), (0.0105, 0.001), (2.0, 0.001), (1.0, 1.0), (1.0, 0.7)]
)
def test_sample_estimate_is_the_sample_grid(t_end, dt):
    sim = preset_config(
        "paper", [f"simulation.t_end={t_end!r}", f"simulation.output_dt={dt!r}"]
    ).simulation
    assert sim.samples() == len(sample_times(t_end, dt))


def test_output_samples_are_limited_before_a_run():
    # 5e6 samples (~3 GB for a rigid run) used to be accepted
    many = ["simulation.t_end=5000", "simulation.output_dt=0.001"]
    message = _message(preset_config, "paper", many)
    assert _is_safe_line(message)
    for needle in (
        "simulation.output_dt",
        "simulation.t_end",
        "5000001 output samples",
        "simulation.max_samples = 2000000",
        "50000000",
    ):
        assert needle in message, (needle, message)
    assert preset_config("paper", [*many, "simulation.max_samples=5000001"]).simulation.t_end
    # the default limit is inclusive: 2e6 samples pass, one more does not
    edge = ["simulation.output_dt=0.5", "simulation.t_end=999999.5"]
    assert preset_config("paper", edge).simulation.samples() == 2_000_000
    assert "2000001 output samples" in _message(
        preset_config, "paper", ["simulation.output_dt=0.5", "simulation.t_end=1e6"]
    )


@pytest.mark.parametrize(
    ("value", "needle"),
    [
        ("5e7", None),
        ("50000001", "<= 50000000"),
        ("1", ">= 2"),
        ("2.5", "wrong type"),
        ("true", "wrong type"),
        ("'lots'", "wrong type"),
        ("nan", "max_samples"),
    ],
)
def test_max_samples_range(value, needle):
    item = f"simulation.max_samples={value}"
    if needle is None:
        assert preset_config("paper", [item]).simulation.max_samples == 50_000_000
    else:
        message = _message(preset_config, "paper", [item])
        assert "simulation.max_samples" in message and needle in message


def test_max_samples_round_trips_as_an_integer():
    config = preset_config("paper", ["simulation.max_samples=3000000"])
    text = to_toml(config)
    assert "max_samples = 3000000\n" in text
    import tomllib

    assert build_config(tomllib.loads(text)) == config
