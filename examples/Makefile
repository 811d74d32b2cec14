# Build every example's set-point CSV and curves JSON: `make -C examples`.
# A motion program is a source file; its CSV is the object file trajc compiles from it.
TRAJC ?= trajc
TASKS := $(wildcard *.yaml)

all: $(TASKS:.yaml=.csv) $(TASKS:.yaml=.json)

%.csv: %.yaml
	$(TRAJC) compile $< --fields position,velocity,acceleration

%.json: %.yaml
	$(TRAJC) compile $< --format json

# Every task depends on its robot; rebuild when a URDF changes (or a station profile).
$(TASKS:.yaml=.csv) $(TASKS:.yaml=.json): $(wildcard ../robots/*.urdf)
belt_profile_ur5e.csv belt_profile_ur5e.json: profiles/belt_speedup.csv

clean:
	rm -f $(TASKS:.yaml=.csv) $(TASKS:.yaml=.json) $(TASKS:.yaml=.png)

.PHONY: all clean
