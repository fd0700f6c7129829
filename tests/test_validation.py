"""Bad command-line values and bad specs are refused before any job runs, each with a message
naming the problem; what a spec may hold reaches M2 unchanged."""

from __future__ import annotations

import json

import pytest

from driver.cli import main
from driver.errors import DriverError
from driver.jobs import run_batch, validate

RM = {"kind": "rm", "n": 2, "seed": 1, "field": 32003}


@pytest.mark.parametrize("option,value", [("--timeout", "inf"), ("--timeout", "nan"), ("--timeout", "0"),
                                          ("--timeout", "-1"), ("--timeout", "soon"), ("--memory-mb", "0"),
                                          ("--memory-mb", "-5")])
def test_bad_limits_on_the_command_line(option, value, capsys):
    with pytest.raises(SystemExit) as exc:
        main(["job", json.dumps({"kind": "probe", "behaviour": "ok"}), option, value])
    assert exc.value.code == 2
    err = capsys.readouterr().err
    assert option in err and ("positive" in err or "at least 1" in err or "not a number" in err)


@pytest.mark.parametrize("spec,message", [
    ({**RM, "options": [1]}, "'options' of kind 'rm' must be an object"),
    ({**RM, "options": "x"}, "'options' of kind 'rm' must be an object"),
    ({**RM, "options": {"strategy": 3}}, "option 'strategy' of kind 'rm' must be str"),
    ({**RM, "options": {"betti": True}}, "unknown option 'betti'"),
    ({**RM, "field": -5}, "must be a prime (or 0 for QQ), got -5"),
    ({**RM, "field": 1}, "must be a prime (or 0 for QQ), got 1"),
    ({"kind": "dv_section", "descriptor": "F+lambda", "seed": 2, "field": 0}, "must be a prime, got 0"),
    ({**RM, "field": 32004}, "must be a prime (or 0 for QQ), got 32004"),
    ({**RM, "timeout": float("inf")}, "positive, finite number of seconds"),
    ({**RM, "sed": 1}, "unknown field(s) 'sed' for kind 'rm'"),
    ({"kind": "dv_section", "descriptor": "F+lambda", "seed": 2, "field": 32003, "fields": 7}, "unknown field(s)"),
    ({"kind": "probe", "behaviour": "echo", "text": "a\nb"}, "control character"),
    ({"kind": "probe", "behaviour": "echo", "text": "x" * 1001}, "at most 1000"),
    ({"kind": "probe", "behaviour": "ok", "value": float("nan")}, "not a finite number"),
])
def test_bad_specs_are_refused(spec, message):
    with pytest.raises(DriverError, match=None) as exc:
        validate(spec)
    assert message in str(exc.value)


def test_a_spec_with_infinity_from_the_command_line(capsys):
    assert main(["job", '{"kind": "probe", "behaviour": "ok", "timeout": Infinity}']) == 1
    assert "finite" in capsys.readouterr().err


def test_unicode_strings_reach_m2_and_come_back(m2_available):
    text = "λ→∞, ü, ∑ aᵢ"
    [o] = run_batch([{"kind": "probe", "behaviour": "echo", "text": text}])
    assert o["status"] == "done" and o["result"] == {"text": text}


def test_a_worker_with_other_code_refuses_the_jobs():
    [o] = run_batch([{"kind": "probe_py", "behaviour": "ok", "seed": 1}], code={"probe": "0123456789abcdef"})
    assert (o["status"], o["reason"]) == ("failed", "code-mismatch")
    assert "other code" in o["error"] and "0123456789abcdef" in o["error"]
