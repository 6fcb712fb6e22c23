# The two commands of the README, and a few more. Every target installs what is missing and builds first.
.PHONY: demo demo-offline test bench build clean
demo:
	@bash scripts/demo_sim.sh
demo-offline:
	@bash scripts/demo.sh
test:
	@bash scripts/run_tests.sh
bench:
	@bash scripts/bench.sh
build:
	@bash scripts/build.sh
clean:
	rm -rf .ws
