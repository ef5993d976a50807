"""Issue 24's measurement on benchmarks/specs/certificate/*.yaml: solve seeds, fly each feasible
plan with the independent Monte Carlo (closed_loop_independent_mc.py, 2000 runs, CP 99.9%).

Usage: /usr/bin/python3 certificate_heldout.py IDPRTL OUTDIR [--seeds 1-5] [--extra "ARGS"]
       [--specs a.yaml,b.yaml] [--time-limit S]
Prints one line per (spec, seed) and a summary per spec: feasible count, median solve wall time,
and per plan: relied pairs with CP upper bound below 1 - eps, certified pairs below
1 - eps - 3 SE (and their share), below 0.9."""
import os, re, subprocess, sys, time, statistics, json

here = os.path.dirname(os.path.abspath(__file__))
args = sys.argv[1:]
def opt(name, default):
    if name in args:
        i = args.index(name); v = args[i + 1]; del args[i:i + 2]; return v
    return default
seeds = opt("--seeds", "1-5"); a, b = map(int, seeds.split("-"))
extra = opt("--extra", "").split()
limit = opt("--time-limit", "60")
specs = opt("--specs", ",".join(os.path.join(here, "specs/certificate", f) for f in
                                ("steep_range.yaml", "capped_steep.yaml", "quadrotor_camera.yaml"))).split(",")
idprtl, out = args[0], args[1]
os.makedirs(out, exist_ok=True)
for spec in specs:
    name = os.path.basename(spec)[:-5]
    times, feasible, rows = [], 0, []
    for seed in range(a, b + 1):
        plan = os.path.join(out, f"{name}_{seed}.json")
        t0 = time.time()
        r = subprocess.run([idprtl, "solve", spec, "--seed", str(seed), "--quiet", "--time-limit", limit,
                            "-o", plan] + extra, capture_output=True, text=True)
        dt = time.time() - t0; times.append(dt)
        line = f"{name} seed {seed}: exit {r.returncode} {dt:.2f} s"
        if r.returncode == 0:
            feasible += 1
            mc = subprocess.run([sys.executable, os.path.join(here, "closed_loop_independent_mc.py"), spec,
                                 plan, "2000", "--cp-beta", "0.001"], capture_output=True, text=True).stdout
            cp = re.search(r"plan's cells: (\d+)/(\d+) with CP", mc)
            ev = re.search(r"every certified pair: (\d+)/(\d+) below 1 - eps - 3 SE \(([\d.]+)%\), (\d+) below 0.9, worst ([\d.]+)", mc)
            line += f"; relied CP-failing {cp.group(1)}/{cp.group(2)}; certified below 3SE {ev.group(1)}/{ev.group(2)} ({ev.group(3)}%), below 0.9 {ev.group(4)}, worst {ev.group(5)}"
            summary = [l for l in r.stdout.splitlines() if "flown" in l]
            if summary: line += "; flown" + summary[0].split("flown", 1)[1]
            plan_json = json.load(open(plan))
            if "statistical_certificate" in plan_json:
                c = plan_json["statistical_certificate"]
                line += f"; rounds {c['rounds']}, tightened {[(t['atom'], round(t['eps'], 4)) for t in c['tightened']]}"
        else:
            line += "; " + (r.stdout.strip().splitlines() or r.stderr.strip().splitlines() or [""])[-1][:160]
        print(line, flush=True)
    print(f"{name}: {feasible}/{b - a + 1} feasible, median solve {statistics.median(times):.2f} s "
          f"(wall clock of the idprtl process; load average {os.getloadavg()[0]:.1f})", flush=True)
