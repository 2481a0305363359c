# shearperc: make the data (LAMMPS), analyze it, test it. See README.md.
SHEARPERC := target/release/shearperc
CARGO ?= cargo

ANALYZE := target/release/shearperc-analyze
SMALL := out/reproduce-small

.PHONY: setup build python test sweep sweep-small data-small analyze-small reproduce-small \
	campaign campaign-slow-end reproduce-rate-law reproduce-slow-end \
	bench-producer bench-data bench bench-peers bench-read accuracy figures

## setup: apt-get the system packages when missing (lammps, openmpi, hdf5), build in release
setup:
	bash scripts/setup.sh

build:
	$(CARGO) build --release

## python: the Python module (pyo3 + maturin, one abi3 wheel in target/wheels/) installed
## into the project's venv target/py: target/py/bin/python -c "import shearperc"
python: setup
	bash scripts/python_module.sh

## test: setup (with the current stable LAMMPS beside Debian's, for tests/lammps_versions.rs),
## then every test (unit tests, real-LAMMPS integration tests, and a real one-node SLURM
## started by tests/slurm_cluster.rs after scripts/setup-slurm.sh)
test:
	bash scripts/setup.sh --lammps current
	$(CARGO) test --release

## sweep: the paper's grid (sweeps/paper.json): SLURM arrays if sbatch exists, else local;
## prints the core-hour estimate and asks above 100 core-hours (YES=1: go ahead without asking;
## SWEEP_ARGS="--only N=2048,rate=1e-3 --sbatch-option --partition=long" for more)
sweep: build
	$(SHEARPERC) sweep --grid sweeps/paper.json $(if $(YES),--yes) $(SWEEP_ARGS)

## sweep-small: N = 256, 512, 1024 at rate 1e-3, 4 realizations, locally (a few minutes)
sweep-small: build
	$(SHEARPERC) sweep --grid sweeps/small.json --scheduler local --jobs 2

## data-small: regenerate the runs shipped in data_small/
data-small: build
	bash scripts/make_data_small.sh

analyze-small: build
	$(ANALYZE) runs/small --out out/small

## reproduce-small (the README's main job): setup; N = 256..2048 at rates 1e-3 and 1e-4,
## 3 realizations x 100 configurations (sweeps/reproduce-small.json); analysis, fits,
## figures; the square-lattice speed-vs-error table; REPORT.md in out/reproduce-small/, with
## the same runs in mean-force threshold units beside (out/reproduce-small-mean-force/); then
## the committed campaign's rate law and slow end (out/rate-law, out/slow-end, ~3 min) put on
## top of REPORT.md, so that it opens with Figs. 1-5 and the exponents beside the paper's
reproduce-small: setup
	$(SHEARPERC) sweep --grid sweeps/reproduce-small.json --scheduler local --jobs 2
	$(ANALYZE) runs/reproduce-small --out $(SMALL)
	{ echo "Square lattice (exact f_c = 1/2, nu = 4/3):"; echo; \
	  target/release/shearperc-accuracy --sizes 16,32,64 --samples 250,500,1000 --out $(SMALL)/accuracy; echo; \
	  echo "This run's granular data, first K frames of every run:"; echo; \
	  bash scripts/frames_vs_error.sh runs/reproduce-small $(SMALL)/frames-vs-error 25 50 100; } > $(SMALL)/accuracy.md
	$(ANALYZE) runs/reproduce-small --out $(SMALL)-mean-force --threshold-unit mean-force
	$(SHEARPERC) report $(SMALL)-mean-force
	$(SHEARPERC) report $(SMALL) --accuracy $(SMALL)/accuracy.md --beside $(SMALL)-mean-force
	bash scripts/reproduce_rate_law.sh results/rate-law out/rate-law
	bash scripts/reproduce_slow_end.sh results/slow-end results/rate-law out/slow-end
	bash scripts/paper_first.sh $(SMALL)/REPORT.md out/rate-law out/slow-end
	@echo "reproduce-small: see $(SMALL)/REPORT.md and $(SMALL)/figures/"

## figures: redraw the figures of out/reproduce-small from its results.h5
figures: build
	$(SHEARPERC) figures $(SMALL)/results.h5

## accuracy: bias and bootstrap sigma of f_c and nu against samples and CPU time (square lattice)
accuracy: build
	target/release/shearperc-accuracy --out out/accuracy

## bench-data: real LAMMPS dumps for the analyzer benchmark (N = 2048 and 16384)
bench-data: build
	$(SHEARPERC) deck --n 2048 --rate 1e-3 --seed 5 --strain-discard 0.1 --strain-between 0.002 --configs 200 --out target/bench-data/n2048 --force
	$(SHEARPERC) deck --n 16384 --rate 1e-3 --seed 5 --strain-discard 0.1 --strain-between 0.002 --configs 60 --out target/bench-data/n16384 --force
	$(SHEARPERC) run target/bench-data/n2048 target/bench-data/n16384

## bench: analyzer throughput vs wc -l / gzip -dc | wc -l, and vs the scipy baseline; then
## bench-peers
bench: build
	python3 -c "import numpy, scipy" 2>/dev/null || python3 -m pip install -q numpy scipy
	$(CARGO) bench --bench analyze
	$(MAKE) bench-peers

## bench-peers: issue 30's table through the binary, --no-cache: the L = 160 lattice (40 and
## 200 frames) and a real run's first 100 frames (plain, gz, zst) against wc -l, scipy and
## OVITO (P_max and chi checked equal); PAUSE_LMP=1 pauses running lmp while timing
bench-peers: setup
	target/py/bin/python -c "import scipy, pandas" 2>/dev/null || target/py/bin/pip install -q scipy pandas
	python3 scripts/bench_peers.py $(if $(PAUSE_LMP),--pause-lmp) --out bench/peers.md

## bench-read: the reader alone (raw frames; frames assembled on 1 and 2 threads) vs the same
## references, on the plain/gz/zst variants `make bench` leaves in target/bench-work (or cut
## from a campaign run: scripts/bench_read_data.py RUN target/bench-work/NAME FRAMES)
bench-read: build
	$(CARGO) bench --bench read

bench-producer: build
	bash scripts/bench_producer.sh bench/producer 2

## campaign: the rate-law campaign (sweeps/rate-law.json) locally and resumably; each finished
## run's partials, run.json and in.lmp are committed under results/rate-law (JOBS=2 by default)
JOBS ?= 2
campaign: setup
	bash scripts/campaign.sh --grid sweeps/rate-law.json --jobs $(JOBS) --commit

## campaign-slow-end: the slow-end runs (sweeps/slow-end.json, issue 26: rates 1e-5 to 1e-6 with
## rigid clusters), resumable; commits each run's results under results/slow-end (one job: the
## runs are long and the machine's second core stays free)
campaign-slow-end: setup
	bash scripts/campaign.sh --grid sweeps/slow-end.json --jobs 1 --commit

## reproduce-rate-law: from the committed partials only: merge, fit, draw in both threshold
## units, out/rate-law/REPORT.md (seconds; no LAMMPS)
reproduce-rate-law: build
	bash scripts/reproduce_rate_law.sh results/rate-law out/rate-law

## reproduce-slow-end: issue 26 C from the committed partials only: the slow end with rigid
## clusters beside the fast end, every rate combined (Fig. 3, the crossover with rc free),
## out/slow-end/REPORT.md (under a minute; no LAMMPS)
reproduce-slow-end: build
	bash scripts/reproduce_slow_end.sh results/slow-end results/rate-law out/slow-end
