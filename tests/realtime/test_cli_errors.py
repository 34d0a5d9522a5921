"""drive and simcar: bad options get one line that names the option, the value and
what was expected, exit code 2, and nothing is run."""

import pytest

from pathinvariant.cli import main
from pathinvariant.realtime import DriveSettings


@pytest.mark.parametrize("argv, match", [
    (["--pose", "tcp://127.0.0.1:1"],
     "--pose = 'tcp://127.0.0.1:1': expected udp://HOST:PORT or a .csv file"),
    (["--pose", "udp://127.0.0.1"], "--pose = 'udp://127.0.0.1': expected udp://HOST:PORT"),
    (["--pose", "udp://127.0.0.1:0", "--command", "udp://x"],
     "--command = 'udp://x': expected udp://HOST:PORT"),
    (["--pose", "udp://127.0.0.1:0", "--rate", "0"], "error: --rate = 0.0: expected a number > 0"),
    (["--pose", "udp://127.0.0.1:0", "--rate", "nan"], "error: --rate = nan: expected"),
    (["--pose", "udp://127.0.0.1:0", "--watchdog", "-1"], "error: --watchdog = -1.0"),
    (["--pose", "udp://127.0.0.1:0", "--max-pose-age", "-1"], "error: --max-pose-age = -1.0"),
    (["--pose", "udp://127.0.0.1:0", "--pwm-gain", "0"], "error: --pwm-gain = 0.0"),
    (["--pose", "missing.csv"], "--pose 'missing.csv': cannot read"),
])
def test_drive_option_errors(argv, match, tmp_path, capsys, monkeypatch):
    monkeypatch.chdir(tmp_path)
    code = main(["drive", "paper-circle-outside", "--out", str(tmp_path / "out"), *argv])
    err = capsys.readouterr().err.strip().splitlines()
    assert code == 2 and len(err) == 1
    assert err[0].startswith("pathinvariant drive: error: ") and match in err[0]
    assert not (tmp_path / "out").exists()


@pytest.mark.parametrize("argv, match", [
    (["--listen", "udp://127.0.0.1:0", "--send", "udp://127.0.0.1:9", "--loss", "2"],
     "loss = 2.0: expected a probability in [0, 1)"),
    (["--listen", "127.0.0.1:0", "--send", "udp://127.0.0.1:9"],
     "--listen = '127.0.0.1:0': expected udp://HOST:PORT"),
    (["--listen", "udp://127.0.0.1:0", "--send", "udp://127.0.0.1:9", "--steer-lag", "-1"],
     "steer_lag = -1.0: expected a number >= 0"),
])
def test_simcar_option_errors(argv, match, capsys):
    code = main(["simcar", "paper-circle-outside", *argv])
    err = capsys.readouterr().err.strip().splitlines()
    assert code == 2 and len(err) == 1 and match in err[0]


@pytest.mark.parametrize("field, value, match", [
    ("duration", 0.0, "duration = 0.0: expected a time > 0"),
    ("spin", 0.5, "spin = 0.5: expected 0 <= spin < 1/rate"),
    ("command_format", "xml", "command_format = 'xml'"),
])
def test_drive_settings(field, value, match):
    with pytest.raises(ValueError, match=match):
        DriveSettings(**{field: value})
