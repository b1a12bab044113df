"""sloshsph from Python: load a case, change a copy, run both, compare the wall pressure.

    python examples/python_api.py [--end-time SECONDS] [--out FOLDER]

Kishev et al. (2006)'s tank in sway at 10 mm spacing with Lennard-Jones walls, without and
with the 0.1 m vertical baffle; prints each run's largest left-wall pressure after the first
second (the start rings acoustically) and its reduction, and writes both output folders.
"""

import argparse

import sloshsph as ss


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--end-time", type=float, default=4.0, help="simulated time [s]")
    parser.add_argument("--out", default="out/python-api", help="folder for the two runs")
    args = parser.parse_args()

    case = ss.load_case("kishev-2006", dx=0.01, end_time=args.end_time,
                        set={"sph.boundary": "lennard_jones"})
    baffled = case.replace(set={"baffle": [{"shape": "vertical", "x": 0.3, "height": 0.1, "thickness": 0.006}]})

    peaks = {}
    for label, c in (("no baffle", case), ("baffle 0.1 m", baffled)):
        res = ss.run(c, out=f"{args.out}/{label.replace(' ', '-')}", progress=False)
        p = res.probes                                       # pandas: time + one column per probe
        late = p[p["time"] >= min(1.0, 0.5 * args.end_time)]
        peaks[label] = late["left_20mm"].max()
        print(f"{label:>13}: {res.summary['steps']} steps, max left_20mm {peaks[label]:8.1f} Pa, "
              f"largest |F| on the tank {res.forces['tank_fx'].abs().max():7.1f} N/m, "
              f"{len(res.impacts)} impacts")
    change = 100.0 * (1.0 - peaks["baffle 0.1 m"] / peaks["no baffle"])
    print(f"the baffle takes {change:.0f} % off the left-wall peak")


if __name__ == "__main__":
    main()
