"""The malformed-scenario corpus: every input refused before any work, naming its field, and
``scenario check`` refusing exactly what ``run`` refuses (issue 12: one validation path)."""

import contextlib

import pytest
import yaml
from typer.testing import CliRunner

from posmoor.cli import app
from posmoor.errors import PosmoorError
from posmoor.scenario.loader import load_scenario
from posmoor.scenario.validate import prepare
from posmoor.simulation.engine import Simulation
from tests.scenario.corpus import BASE, BUILD, MUTATIONS, TEXTS, write_case

runner = CliRunner()
ALL = MUTATIONS + BUILD + TEXTS


def _ids(case):
    return case[0]


#: cases that warn on their way to the refusal, with what the warning must say
WARNS = {"waves-band-outside-db": "lie outside the database band"}


def _expected_warning(case, times: int = 1):
    """pytest.warns for a case that warns before it is refused (and checks how many times),
    else nothing: the warning is part of what the case asserts, not noise."""
    if case[0] not in WARNS:
        return contextlib.nullcontext()

    @contextlib.contextmanager
    def ctx():
        with pytest.warns(UserWarning, match=WARNS[case[0]]) as rec:
            yield
        assert sum(WARNS[case[0]] in str(w.message) for w in rec) == times

    return ctx()


def test_corpus_is_large_and_the_base_is_valid(tmp_path):
    assert len(ALL) >= 130
    assert len({c[0] for c in ALL}) == len(ALL)
    f = tmp_path / "base.yaml"
    f.write_text(yaml.safe_dump(BASE))
    prep = prepare(load_scenario(str(f)))
    assert prep.simulation.n_steps == 1000


@pytest.mark.parametrize("case", ALL, ids=_ids)
def test_refused_naming_the_field(tmp_path, case):
    _, _, cls, needle = case
    f = write_case(tmp_path, case)
    with _expected_warning(case), pytest.raises(PosmoorError) as info:
        prepare(load_scenario(f))
    err = info.value
    assert type(err) is cls, (type(err), str(err))
    assert needle in str(err), str(err)
    # a short excerpt of the value, never the whole (alias-expanded) thing
    assert len(str(err)) < 2000


class _Integrated(Exception):
    """Raised if a run got past validation into the time loop."""


def _boom(self, *a, **k):
    raise _Integrated("BOOM: integration started")


@pytest.mark.parametrize("case", ALL, ids=_ids)
def test_check_and_run_agree(tmp_path, monkeypatch, case):
    monkeypatch.setattr(Simulation, "run", _boom)
    f = write_case(tmp_path, case)
    with _expected_warning(case, times=2):  # once by each path
        rc = runner.invoke(app, ["scenario", "check", f])
        rr = runner.invoke(app, ["run", f, "-o", str(tmp_path / "out")])
    assert rc.exit_code == rr.exit_code == 2, (rc.output, rr.output)
    assert rc.output == rr.output
    assert rc.output.startswith("error:") and "Traceback" not in rc.output
    assert not (tmp_path / "out").exists()  # nothing written for a refused run


def test_a_valid_input_passes_both_paths(tmp_path, monkeypatch):
    monkeypatch.setattr(Simulation, "run", _boom)
    f = tmp_path / "base.yaml"
    f.write_text(yaml.safe_dump(BASE))
    rc = runner.invoke(app, ["scenario", "check", str(f)])
    assert rc.exit_code == 0 and "valid" in rc.output
    rr = runner.invoke(app, ["run", str(f), "-o", str(tmp_path / "out")])
    assert rr.exit_code == 70 and "BOOM" in rr.output  # run reached the time loop
