"""Test hook (on PYTHONPATH only in tests that set it): a worker that segfaults.

With ``PP_PIN_TEST_CRASH_MU`` set, the sweep run whose ``contact.friction.mu`` equals it
kills its worker process with SIGSEGV, as a crash in a native library would; with
``PP_PIN_TEST_CRASH_CORNER`` set, so does the tuning trial on that plant corner; with
``PP_PIN_TEST_FORKED_FIGURE`` set, the figures of a run are drawn in forked processes and
each one of them hangs (``slow``) or dies of SIGSEGV (``crash``) at the last forked
figure; with ``PP_PIN_TEST_SWALLOWED_STOP`` set, loading a scenario sends the process
SIGTERM inside code that catches every exception and goes on; with
``PP_PIN_TEST_SIGNAL_AT_EXIT`` set, the process sends itself SIGTERM as it shuts down.
"""

import functools
import os
import signal

if os.environ.get("PP_PIN_TEST_CRASH_MU"):
    from pp_pin.sweep import runner

    _run_variation = runner.run_variation

    @functools.wraps(_run_variation)
    def run_variation(variation):
        if variation.overrides.get("contact.friction.mu") == float(
            os.environ["PP_PIN_TEST_CRASH_MU"]
        ):
            os.kill(os.getpid(), signal.SIGSEGV)
        return _run_variation(variation)

    runner.run_variation = run_variation

if os.environ.get("PP_PIN_TEST_CRASH_CORNER"):
    from pp_pin.tuning import trial_run  # where a worker finds the tuner's run_trial by name

    _run_trial = trial_run.run_trial

    @functools.wraps(_run_trial)
    def run_trial(job):
        if job[3] == os.environ["PP_PIN_TEST_CRASH_CORNER"]:
            os.kill(os.getpid(), signal.SIGSEGV)
        return _run_trial(job)

    trial_run.run_trial = run_trial

if os.environ.get("PP_PIN_TEST_FORKED_FIGURE"):
    # ``slow``: the forked figure process says so and sleeps; ``crash``: it dies of SIGSEGV
    import time

    from pp_pin import _forked, plotting

    _forked.a_cpu_is_idle = lambda: True  # whatever the machine's load
    _figure = plotting.FIGURES[plotting.FORKED_FIGURES[-1]]
    _parent = os.getpid()

    def _forked_figure(result):
        if os.getpid() != _parent:
            if os.environ["PP_PIN_TEST_FORKED_FIGURE"] == "crash":
                os.kill(os.getpid(), signal.SIGSEGV)
            os.write(2, b"drawing slowly\n")  # one write: a Ctrl-C cannot cut the line
            time.sleep(600)
        return _figure(result)

    plotting.FIGURES[plotting.FORKED_FIGURES[-1]] = _forked_figure

if os.environ.get("PP_PIN_TEST_SWALLOWED_STOP"):
    # as a module's start-up code may: the Terminated the signal raises there is swallowed
    import time

    import pp_pin.scenario

    _load_scenario = pp_pin.scenario.load_scenario

    @functools.wraps(_load_scenario)
    def load_scenario(*args, **kwargs):
        try:
            os.kill(os.getpid(), signal.SIGTERM)
            time.sleep(0.5)  # the handler runs here and raises
        except BaseException:
            pass
        return _load_scenario(*args, **kwargs)

    pp_pin.scenario.load_scenario = load_scenario

if os.environ.get("PP_PIN_TEST_SIGNAL_AT_EXIT"):
    import atexit
    import time

    def _terminate_while_exiting() -> None:  # after the command returned
        os.kill(os.getpid(), signal.SIGTERM)
        time.sleep(1.0)

    atexit.register(_terminate_while_exiting)
