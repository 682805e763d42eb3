# deltawing-rig: the two commands are `make demo` and `make test`; both set up first (idempotent).
SHELL := /bin/bash
.PHONY: setup demo test doctor bench clean

setup:
	@tools/setup.sh

# The tunnel experiment at 20 m/s (RSC sweep, 10 periods in 34 s, vibrometer near the tip) in
# batch mode, recorded to out/demo/bag, then the summary and PNGs of ./rig report.
# The ROS domain: `make demo DOMAIN_ID=N`, else $$ROS_DOMAIN_ID, else a free private one.
DEMO_SCENARIO := ros_ws/src/deltawing_bringup/scenarios/tunnel_20ms_rsc_sweep.yaml
demo: setup
	@rm -rf out/demo && mkdir -p out/demo
	@./rig launch $(DEMO_SCENARIO) --record out/demo/bag --log-dir out/demo/logs $(if $(DOMAIN_ID),--domain-id $(DOMAIN_ID))
	@./rig bag info out/demo/bag
	@./rig report out/demo/bag --out out/demo

# Three pytest-xdist workers on the 2 cores: graph tests mostly wait on DDS and the wall clock (with
# two workers the run used 1.25 cores; measured at 77a8354: pytest 9 min 17 s with -n 2, 7 min 45 s
# with -n 3, both all passed). One file's tests on one worker (module fixtures shared), each worker
# on its own slice of ROS domains.
test: setup
	@source tools/env.sh && python -m pytest -n 3 --dist loadfile tests

bench: setup
	@source tools/env.sh && for b in bench/bench_*.py; do python $$b; done

clean:
	rm -rf ros_ws/build ros_ws/install ros_ws/log
