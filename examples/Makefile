# Build every example's set-point CSV and curves JSON: `make -C examples`.
# A motion program is a source file; its CSV is the object file trajc compiles from it.
TRAJC ?= trajc
TASKS := $(filter-out %.ros2.yaml,$(wildcard *.yaml))
FIELDS := position,velocity,acceleration

all: $(TASKS:.yaml=.csv) $(TASKS:.yaml=.json)

# One compile writes both (a pattern rule's targets are made together by one recipe) and a
# depfile naming every file it read: the task, its URDF, joint_limits.yaml files, station
# profiles, meshes. So a task rebuilds exactly when one of its own inputs changes.
%.csv %.json: %.yaml
	$(TRAJC) compile $< --format csv,json --fields $(FIELDS) --depfile $*.d

-include $(TASKS:.yaml=.d) batch.d

# Every task in one process: numpy, torch and each robot load once (rebuilds them all).
batch:
	$(TRAJC) compile $(TASKS) --format csv,json --fields $(FIELDS) --depfile batch.d

clean:
	rm -f $(TASKS:.yaml=.csv) $(TASKS:.yaml=.json) $(TASKS:.yaml=.png) $(TASKS:.yaml=.d) batch.d

.PHONY: all batch clean
