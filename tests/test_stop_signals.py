"""The stop policy's signal handler (cli/app.py StopSignals) never raises anything but KeyboardInterrupt.

A handler runs between any two bytecodes of the main thread, also while a module is half imported: rich
loads its Unicode width tables lazily, and printing through rich from the handler then raised (an
AttributeError of the half-made module), so a stopped `optimize` ended with 1 instead of 130 (seen once
in the held-down Ctrl-C terminal test). Here printing fails as it did then."""
import importlib
import signal

import pytest

cli_app = importlib.import_module("linkopt.cli.app")  # the module (linkopt.cli.app names the typer app too)


@pytest.fixture
def failing_print(monkeypatch):
    def boom(*args, **kwargs):
        raise AttributeError("partially initialized module 'rich._unicode_data.unicode17-0-0'")
    monkeypatch.setattr(cli_app.err, "print", boom)


def test_the_first_stop_raises_keyboard_interrupt_even_when_rich_cannot_print(failing_print, capfd):
    stops = cli_app.StopSignals("stopping: writing the best design so far", "already stopping")
    with pytest.raises(KeyboardInterrupt):
        stops._handle(signal.SIGINT, None)
    assert "stopping: writing the best design so far" in capfd.readouterr().err
    assert stops.count == 1


def test_later_stops_are_noted_without_raising_when_rich_cannot_print(failing_print, capfd):
    stops = cli_app.StopSignals("stopping", "already stopping: the best design is being written")
    with pytest.raises(KeyboardInterrupt):
        stops._handle(signal.SIGINT, None)
    stops._handle(signal.SIGINT, None)  # must not raise
    stops._handle(signal.SIGTERM, None)
    assert "already stopping: the best design is being written" in capfd.readouterr().err
    assert stops.count == 3


def test_within_held_a_stop_is_noted_not_raised_when_rich_cannot_print(failing_print, capfd):
    stops = cli_app.StopSignals("stopping", "already stopping")
    with stops.held():
        stops._handle(signal.SIGINT, None)
    assert stops.stopped and "already stopping" in capfd.readouterr().err
