"""The constructors' documented arguments are exactly their signatures (the docs cannot drift)."""

import inspect
import re

import pytest

from fishbot.envs.fish_gates_v0 import WRAPPER_ARGS, FishGatesEnv, FishSchoolVectorEnv
from fishbot.envs.school import FishSchool


def params(cls: type) -> list[str]:
    sig = inspect.signature(cls.__init__)
    ps = [p for name, p in sig.parameters.items() if name != "self"]
    assert all(p.kind is inspect.Parameter.KEYWORD_ONLY for p in ps), f"{cls.__name__}: keyword-only"
    return [p.name for p in ps]


def section(doc: str, heading: str) -> str:
    """The text of a ``## heading`` section of a gymnasium-style class docstring."""
    match = re.search(rf"^\s*## {heading}\n(.*?)(?=^\s*## |\Z)", doc, re.S | re.M)
    assert match, f"no '## {heading}' section"
    return match.group(1)


def bullet_names(text: str) -> list[str]:
    """Argument names of the bullets: the ``names`` before each bullet's first colon."""
    names = []
    for line in text.splitlines():
        line = line.strip()
        if line.startswith("* "):
            names += re.findall(r"``(\w+)``", line.split(":", 1)[0])
    return names


def test_single_env_arguments_documented():
    documented = bullet_names(section(FishGatesEnv.__doc__, "Arguments"))
    assert documented == params(FishGatesEnv)  # every one, nothing extra, signature order


def test_vector_env_arguments_documented():
    text = section(FishSchoolVectorEnv.__doc__, "Arguments")
    own = bullet_names(text)
    rest = re.findall(r"``(\w+)``", text.split("Every other argument", 1)[1])
    assert sorted(own + rest) == sorted(params(FishSchoolVectorEnv))
    assert sorted(rest) == sorted(set(params(FishGatesEnv)) - {"n_fish"})  # "as on FishGatesEnv"


def test_school_arguments_documented():
    doc = inspect.getdoc(FishSchool)
    args = doc.split("Args:\n", 1)[1]
    documented = re.findall(r"^    (\w+):", args, re.M)
    assert documented == params(FishSchool)


@pytest.mark.parametrize("cls", [FishGatesEnv, FishSchoolVectorEnv])
def test_wrapper_arguments_are_the_school_arguments_plus_their_own(cls):
    own = [p for p in params(cls) if p in WRAPPER_ARGS]
    school = [p for p in params(cls) if p not in WRAPPER_ARGS]
    assert sorted(school) == sorted(set(params(FishSchool)) - {"n_fish"})  # n_fish: each wrapper's own
    assert "render_mode" in own and "render_camera" in own
    for name in school:  # same defaults as the school, so a wrapper never silently differs
        wrapper_default = inspect.signature(cls.__init__).parameters[name].default
        assert wrapper_default == inspect.signature(FishSchool.__init__).parameters[name].default, name
