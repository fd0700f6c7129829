"""The M2 job runner turns every kind of failure into an M2Failure with a reason."""

import pytest

from driver.errors import DriverError, M2Failure
from driver.m2run import run_script


def write(tmp_path, body):
    p = tmp_path / "job.m2"
    p.write_text('needsPackage "JSON";\nspec = fromJSON get scriptCommandLine#1;\nout = scriptCommandLine#2;\n' + body)
    return p


def test_spec_strings_are_data(m2_available, tmp_path):
    # a string field holding M2 code is read as a literal, never evaluated
    script = write(tmp_path, 'out << toJSON(new HashTable from {"echo" => spec#"s"}) << close;\n')
    code = "; exit 1; error injected; "
    assert run_script(script, {"s": code}, timeout=120) == {"echo": code}


def test_spec_strings_with_quotes_are_rejected(tmp_path):
    with pytest.raises(DriverError, match="quote or backslash"):
        run_script(write(tmp_path, ""), {"s": '"; error "injected"; "'}, timeout=120)


def test_error_is_reported(m2_available, tmp_path):
    with pytest.raises(M2Failure) as exc:
        run_script(write(tmp_path, 'error "deliberate failure";\n'), {}, timeout=120)
    assert exc.value.reason == "error" and "deliberate failure" in str(exc.value)


def test_timeout_is_reported(m2_available, tmp_path):
    with pytest.raises(M2Failure) as exc:
        run_script(write(tmp_path, 'while true do 1;\n'), {}, timeout=3)
    assert exc.value.reason == "timeout"


def test_no_json_and_invalid_json(m2_available, tmp_path):
    with pytest.raises(M2Failure) as exc:
        run_script(write(tmp_path, '1;\n'), {}, timeout=120)
    assert exc.value.reason == "no-json"
    with pytest.raises(M2Failure) as exc:
        run_script(write(tmp_path, 'out << "{not json" << close;\n'), {}, timeout=120)
    assert exc.value.reason == "invalid-json"
