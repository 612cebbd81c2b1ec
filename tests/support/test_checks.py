"""checks.py: the one set of checks every value goes through (type, range, implied work)."""

from __future__ import annotations

import pytest
from hypothesis import HealthCheck, given, settings

from absprob.cli import main
from absprob.support import checks
from absprob.support.checks import check_range, check_work, cut, parse_address, shown
from absprob.errors import ParameterError
from absprob.experiments.run.cells import check_run, implied_work
from absprob.experiments.run.config import load_config, parse_config, scale_config
from absprob.experiments.studies.sensitivity import vary
from tests.fuzz.inputs import VALID_CONFIG, addresses, config_texts, outcome, run_checked, vary_items


def test_shown_cuts_long_values_and_describes_integers_python_cannot_print():
    assert shown("abc") == "'abc'" and shown(3) == "3"
    long = shown("x" * 1_000_000)
    assert long.startswith("'xxx") and long.endswith("... (1000000 characters)") and len(long) < 100
    assert shown(10**3999) == "an integer of 4000 digits"
    assert shown(10**20000) == "an integer of over 4000 digits"
    assert shown("\ud800") == "'\\ud800'"  # escaped: printable whatever the terminal
    assert cut("y" * 200) == "y" * 60 + "... (200 characters)" and cut("short") == "short"


@pytest.mark.parametrize("value, message", [
    (float("inf"), "x = inf must be a finite number"),
    (float("nan"), "x = nan must be a finite number"),
    (True, "x = True must be a number"),
    ("1", "x = '1' must be a number"),
    (-1, r"x = -1 is out of range: it must lie in \[0, 5\]"),
    (10**4000, r"x = an integer of 4001 digits is out of range"),
], ids=["inf", "nan", "bool", "str", "below", "4001 digits"])
def test_check_range_refuses_wrong_types_non_finite_and_out_of_range(value, message):
    with pytest.raises(ParameterError, match=message):
        check_range("x", value, 0, 5)


def test_check_range_integer_and_open_bounds():
    check_range("n", 3, 1, 10, integer=True)
    with pytest.raises(ParameterError, match="n = 2.5 must be an integer"):
        check_range("n", 2.5, 1, 10, integer=True)
    with pytest.raises(ParameterError, match=r"g = 1.0 is out of range: it must lie in \(0.0, 1.0\)"):
        check_range("g", 1.0, 0.0, 1.0, low_open=True, high_open=True)


@pytest.mark.parametrize("address, message", [
    ("tcp://x:::", "--address = 'tcp://x:::' is not host:port .Port could not be cast"),
    ("host:70000", "--address = 'host:70000' is not host:port .Port out of range"),
    ("tcp://[::1", "is not host:port .Invalid IPv6 URL"),
    ("host:0", "port 0 is not a port"),
    ("ho st:1", "holds a blank or control character"),
    (":8786", "it names no host"),
    ("", "is not host:port"),
])
def test_parse_address_refuses_what_urllib_cannot_read(address, message):
    with pytest.raises(ParameterError, match=message):
        parse_address(address)


def test_parse_address_reads_host_and_port():
    assert parse_address("tcp://10.0.0.1:8786") == ("10.0.0.1", 8786)
    assert parse_address("head", default_port=6379) == ("head", 6379)
    assert parse_address("[::1]:1") == ("::1", 1)


def test_check_work_refuses_beyond_an_hour_unless_allowed():
    check_work(checks.LONG_SECONDS, "a run", allow_long=False)
    check_work(3 * checks.LONG_SECONDS, "a run", allow_long=False, workers=4)  # 45 minutes on 4 workers
    with pytest.raises(ParameterError, match=r"a run implies up to about 2.0 hours of work on one core, beyond "
                                             r"60 minutes: give --allow-long to run it anyway"):
        check_work(2 * checks.LONG_SECONDS, "a run", allow_long=False)
    check_work(1e12, "a run", allow_long=True)


def test_implied_work_is_counted_by_hand_on_a_small_configuration():
    config = parse_config('scale = "quick"\nexperiments = ["10"]\n[learning]\nepisodes = 7\nhorizon = 11\n'
                          '[knowledge]\nsources = ["S1", "S2", "S3"]\norderings = 2\nmax_iterations = 5\n'
                          '[fig10]\ntargets = ["T1", "T2"]\nn = 3\nexecutions = 4\nmethods = ["generalized", "LG2", "no_transfer"]\n'
                          '[fig11]\nn_values = [1, 3]\n[fig12]\nn = 3\n[sizes]\nn = 3\n')
    steps, iterations, largest = implied_work(config)
    assert steps == 3 * 1 * 2 * 4 * 7 * 11
    # own: 3 sources x 5; per ordering (2) the generalized policy and LG2's library of n = 3 tasks
    assert iterations == 3 * 5 + 2 * 3 * 5 * 2
    assert largest == "fig10: 3 methods x 1 n x 2 targets x 4 executions x 7 episodes x horizon 11"


@pytest.mark.parametrize("scale", ["quick", "paper"])
def test_the_scales_pass_without_allow_long_on_one_core(scale):
    check_run(scale_config(scale), scale, allow_long=False, workers=1)


def test_a_paper_scale_with_a_long_horizon_is_refused_naming_its_largest_experiment():
    config = scale_config("paper").replace(learning=scale_config("paper").learning.replace(horizon=100_000))
    with pytest.raises(ParameterError, match=r"the paper \(fig10: 7 methods x 1 n x 15 targets x 100 executions x "
                                             r"2000 episodes x horizon 100000; 3.4e\+05 planning iterations x tasks\) implies up to about 37.5 hours of work on "
                                             r"2 workers"):
        check_run(config, "the paper", allow_long=False, workers=2)
    check_run(config, "the paper", allow_long=True, workers=2)


def test_a_run_whose_curves_exceed_the_memory_is_refused_even_when_allowed(monkeypatch):
    monkeypatch.setattr(checks, "physical_memory", lambda: 10**6)
    with pytest.raises(ParameterError, match=r"the quick scale \(216 cells of up to 2000 episodes\) needs about"):
        check_run(scale_config("quick"), "the quick scale", allow_long=True)


# -- generated values (tests/fuzz/inputs.py): a result or one short line naming where -------------

FAST = settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture,
                                                                      HealthCheck.too_slow])


@FAST
@given(address=addresses())
def test_generated_addresses_give_a_host_and_port_or_one_line(address):
    if outcome(lambda: parse_address(address), "--address") == "ok":
        host, port = parse_address(address)
        assert host and (port is None or 1 <= port <= 65535)


BASE = parse_config(VALID_CONFIG, "base.toml")


@FAST
@given(item=vary_items())
def test_generated_vary_items_give_checked_runs_or_one_line(item):
    if outcome(lambda: vary(BASE, item), "--vary") == "ok":
        for run in vary(BASE, item):
            run_checked(run.config, f"run {run.name[:40]}")


@FAST
@given(text=config_texts())
def test_generated_configurations_that_load_pass_the_work_check_only_within_the_hour(tmp_path, text):
    path = tmp_path / "c.toml"
    path.write_bytes(text.encode("utf-8", errors="surrogatepass"))
    if outcome(lambda: load_config(path), str(path)) == "ok":
        run_checked(load_config(path), str(path))


@pytest.mark.parametrize("text", ["١", "٣٠", "１２", "1.5\u0660"])
def test_an_options_number_is_read_in_ascii_digits_only(text):
    # int('١') is 1 and float('１２') 12.0 in Python: an option given in another script's digits
    # is refused rather than read as a number the user did not type
    with pytest.raises(ValueError):
        checks.integer(text)
    with pytest.raises(ValueError):
        checks.number(text)
    assert checks.integer("-12") == -12 and checks.number("2.5e-3") == 0.0025


def test_the_command_line_refuses_a_seed_in_other_digits(capsys):
    with pytest.raises(SystemExit):
        main(["learn", "--goal", "3,3", "--seed", "١"])
    assert "argument --seed: invalid integer value: '١'" in capsys.readouterr().err
