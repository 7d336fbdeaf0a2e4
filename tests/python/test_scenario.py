"""Scenarios from a file or a dict, with overrides, validated as the command line validates
them; errors as tribodem.Error with the file, line and key."""
import os
import re
import tomllib

import pytest

import tribodem
from conftest import BAD, PAPC, SMALL


def test_file_and_dict_give_the_same_scenario():
    from_file = tribodem.load_scenario(PAPC)
    with open(PAPC, "rb") as f:
        from_dict = tribodem.load_scenario(tomllib.load(f))
    assert from_file.resolved_toml == from_dict.resolved_toml
    assert from_file.source_file == PAPC and from_dict.source_file == "<dict>"


def test_overrides_as_strings_or_a_dict():
    as_dict = tribodem.load_scenario(PAPC, SMALL)
    as_text = tribodem.load_scenario(PAPC, [f"{k}={tribodem.toml_value(v)}" for k, v in SMALL.items()])
    assert as_dict.resolved_toml == as_text.resolved_toml
    assert as_dict.duration == pytest.approx(0.002)
    assert as_dict.resolved["container"]["size"] == [0.02, 0.02, 0.04]
    assert as_dict.resolved["species"][0]["mass"] == pytest.approx(1.5e-3)
    assert tribodem.check(as_dict) > 100


def bad_cases():
    """The command line's bad scenarios that name a line of their own file (no arguments of their own)."""
    out = []
    for name in sorted(os.listdir(BAD)):
        path = os.path.join(BAD, name)
        if not name.endswith(".toml") or not os.path.isfile(path):
            continue
        with open(path, "rb") as f:
            head = [f.readline().decode("utf-8", "replace").strip() for _ in range(3)]
        m = re.match(r"# expect line (\d+): (.*)", head[0])
        if m and not any(h.startswith("# args") or h.startswith("# address") for h in head[1:]):
            out.append(pytest.param(path, int(m.group(1)), m.group(2), id=name))
    return out


@pytest.mark.parametrize("path,line,fragment", bad_cases())
def test_errors_carry_the_file_and_line(path, line, fragment):
    with pytest.raises(tribodem.Error) as info:
        tribodem.check(tribodem.load_scenario(path))
    e = info.value
    assert isinstance(e, RuntimeError)
    assert e.file == path and (line == 0 or e.line == line), str(e)  # line 0: any line
    assert fragment in str(e) and str(e).startswith(f"{path}:{line}:" if line else path)


def test_errors_carry_the_key(tmp_path):
    bad = tmp_path / "bad.toml"
    text = open(PAPC).read().replace('restitution = 0.8', 'restitution = 1.8')
    bad.write_text(text)
    line = 1 + text[:text.index("restitution = 1.8")].count("\n")
    with pytest.raises(tribodem.Error) as info:
        tribodem.load_scenario(bad)
    e = info.value
    assert (e.file, e.line, e.key) == (str(bad), line, "contact.restitution")
    assert e.column == 15 and e.message in str(e)


def test_dict_and_override_errors_name_the_key():
    with open(PAPC, "rb") as f:
        doc = tomllib.load(f)
    doc["contact"]["restitution"] = 1.8
    with pytest.raises(tribodem.Error) as info:
        tribodem.load_scenario(doc, name="mine")
    assert (info.value.file, info.value.key) == ("mine", "contact.restitution")
    with pytest.raises(tribodem.Error) as info:
        tribodem.load_scenario(PAPC, {"contact.restitution": 1.8})
    assert info.value.key == "contact.restitution" and "--set contact.restitution=1.8" in str(info.value)
    doc["contact"]["restitution"] = object()
    with pytest.raises(tribodem.Error, match="contact.restitution.*not a scenario value"):
        tribodem.load_scenario(doc)
