"""The shipped splash-zone scenario config/davit_rescue_boat_splash.yaml (issue 15): the davit boat lowered
into the irregular sea that moves the vessel, simulated offline for 40 s -- the winch's paid-out length is the
profile's closed form, water entries and exits alternate as located events, and the offline bag's water topics
say the boat is dry exactly where the simulation says it is; ``analyze`` reads the bag."""

from __future__ import annotations

import json
import math
from pathlib import Path

import pytest

from multistring_sim.cli import analyze_cmd
from multistring_sim.cli.main import main
from multistring_sim.logs.bag_reader import BagReader

ROOT = Path(__file__).resolve().parent.parent
CONFIG = ROOT / 'config' / 'davit_rescue_boat_splash.yaml'


@pytest.fixture(scope='module')
def run(tmp_path_factory):
    out_dir = tmp_path_factory.mktemp('splash')
    bag = out_dir / 'splash_bag'
    return out_dir, bag


def test_the_shipped_splash_scenario_lowers_the_boat_into_the_sea(run, capsys):
    out_dir, bag = run
    assert main(['simulate', str(CONFIG), '--duration', '40', '--publish-rate', '20', '--json', '--out', str(bag)]) == 0
    out = json.loads(capsys.readouterr().out)
    # the profile: 0.5 m stowed; from 2 s up to 0.5 m/s at 0.25 m/s^2 (2 s, 0.5 m), 0.5 m/s to the brake at
    # 13.7 s (4.85 m), braked at 0.5 m/s^2 (1 s, 0.25 m): 6.1 m paid out, braked, whatever the sea does
    w = out['final']['winches']['davit']
    assert w['braked'] and w['line_speed_mps'] == 0.0
    assert w['paid_out_m'] == pytest.approx(0.5 + 0.5 + 0.5 * (13.7 - 4.0) + 0.25, abs=1e-12)
    water = [(e['t_s'], e['kind']) for e in out['events'] if e['kind'] in ('water_entry', 'water_exit')]
    assert len(water) >= 4 and water[0][1] == 'water_entry' and water[0][0] > 2.0
    assert all(a[1] != b[1] for a, b in zip(water, water[1:], strict=False))  # entries and exits alternate
    assert all(a[0] < b[0] for a, b in zip(water, water[1:], strict=False))
    # every impact (plastic, some near an entry) takes kinetic energy in the metric of the dynamics (M + A(h)),
    # though the boat alone may speed up (the hook's momentum passes to it)
    impacts = [e for e in out['events'] if e['kind'] == 'impact']
    assert impacts and all(e['kinetic_energy_after_j'] <= e['kinetic_energy_before_j'] * (1.0 + 1e-12)
                           for e in impacts)
    # the bag: the water topics at every published sample (20 Hz over 40 s, both ends)
    reader = BagReader(bag)
    recs: dict[str, list] = {'/water/submerged_fraction': [], '/water/wrench': []}
    for rec in reader.records(list(recs)):
        recs[rec.topic].append((rec.publish_time_ns * 1e-9, rec.message))
    frac, wrench = recs['/water/submerged_fraction'], recs['/water/wrench']
    assert len(frac) == len(wrench) == 801
    first_entry = water[0][0]
    for (t, f), (t2, wr) in zip(frac, wrench, strict=True):
        assert t == t2 and 0.0 <= f.data <= 1.0
        force = math.sqrt(wr.wrench.force.x ** 2 + wr.wrench.force.y ** 2 + wr.wrench.force.z ** 2)
        assert (f.data == 0.0) == (force == 0.0)        # in the air no hydrodynamic force at all
        if t < first_entry:
            assert f.data == 0.0
    assert max(f.data for _, f in frac) > 0.0
    report = analyze_cmd.analyze_bag(bag, out_dir / 'report')
    assert report['samples'] == 801 and set(report['strings']) == {'fall', 's1', 's2', 's3', 's4'}
