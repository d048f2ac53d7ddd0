"""The lab's rotor protocol from the command line (issue 16): `fivebar excite/identify
--links-detached` measure the drives alone; `fivebar identify --rotors` takes those rotors
out of the assembled fit, so the description's rotor inertia is the measured one and
zz12R, zz22R come apart. (The accuracy of the protocol is held by the record's test.)"""
import json
import tomllib

import numpy as np
import pytest

from fivebar.runtime.cli import main
from fivebar.runtime.identification.api import read_detached_fit
from fivebar.runtime.identification.fit import IdentificationError
from fivebar.runtime.robot import Robot


@pytest.fixture(scope="module")
def runs(tmp_path_factory):
    d = tmp_path_factory.mktemp("rotors")
    assert main(["excite", "--out", str(d / "det.csv"), "--links-detached", "--duration", "10"]) == 0
    assert main(["identify", str(d / "det.csv"), "--out", str(d / "det"), "--links-detached"]) == 0
    assert main(["excite", "--out", str(d / "asm.csv"), "--duration", "10"]) == 0
    assert main(["identify", str(d / "asm.csv"), "--out", str(d / "asm"), "--rotors", str(d / "det" / "identified.json")]) == 0
    return d


def test_the_detached_run_measures_the_drives_and_describes_no_robot(runs):
    data = json.loads((runs / "det" / "identified.json").read_text())
    assert list(data["quantities"])[:2] == ["rotor_1", "rotor_2"]
    assert "zz12R+rotor" not in data["quantities"]
    assert not (runs / "det" / "identified.toml").exists() and "--rotors" in data["description_failure"]


def test_the_assembled_fit_takes_the_measured_rotors(runs):
    det = json.loads((runs / "det" / "identified.json").read_text())["quantities"]
    asm = json.loads((runs / "asm" / "identified.json").read_text())
    assert "zz12R" in asm["quantities"] and "zz12R+rotor" not in asm["quantities"]
    assert asm["not_identifiable"] == {} and "links detached" in asm["rotor_inertia_from"]
    # The description's rotor inertia: the inverse-variance mean of the two joints' N^2 J_m, over N^2.
    v = np.array([det["rotor_1"]["value"], det["rotor_2"]["value"]])
    w = 1.0 / np.array([det["rotor_1"]["std"], det["rotor_2"]["std"]]) ** 2
    n = Robot.default().parameters.gear_ratio
    toml = tomllib.loads((runs / "asm" / "identified.toml").read_text())
    assert toml["rig"]["rotor_inertia"]["value"] == pytest.approx(float(np.sum(w * v) / np.sum(w)) / n**2, rel=1e-9)
    assert "links detached" in toml["rig"]["rotor_inertia"]["source"]
    Robot.from_file(runs / "asm" / "identified.toml")  # every command loads it


def test_rotors_from_an_assembled_fit_or_with_links_detached_are_refused(runs, capsys):
    with pytest.raises(IdentificationError, match="not a fit of the drives with the links detached"):
        read_detached_fit(runs / "asm" / "identified.json")
    assert main(["identify", str(runs / "det.csv"), "--out", str(runs / "x"), "--links-detached",
                 "--rotors", str(runs / "det" / "identified.json")]) == 2
    assert "--rotors" in capsys.readouterr().err
    assert main(["identify", str(runs / "asm.csv"), "--out", str(runs / "y"), "--rotors", str(runs / "nothing.json")]) == 2
