# kipup: film of a kip-up -> validated biomechanics.
#
# The pipeline, in the order of the study (Ghosh 1974):
#   kip-ingest    Ch. 2.4  open a take, time it by the strobe; subject model
#   kip-digitize  Ch. 2.4  white tapes -> phi, theta, psi per frame
#   kip-smooth    Ch. 2.6  smoothing and rates with propagated error
#   kip-validate  Ch. 2.3  the verification model against the film
#   kip-optimize  Ch. 3    the minimum-time kip-up; forward simulation
#   kip-report    Ch. 2.5  figures and the PDF report
#
#   make            build everything          make check   run every test
#   make demo       the whole reduction       make bench   timings
#   make reduce TAKE=film/kip03.avi STROBE_HZ=13.44   your own take, into
#                   out/kip03/ (see "your own take" below)
#   make -j2 study STUDY=study.ini   every take of a study file, and a
#                   summary page (out/study/summary.pdf)
#   make SANITIZE=1 check   the suite under ASan + UBSan

CC      ?= cc
CXX     ?= g++
SANITIZE ?=

ifeq ($(SANITIZE),1)
  BUILD    ?= build/san
  SANFLAGS := -fsanitize=address,undefined -fno-omit-frame-pointer \
              -fno-sanitize-recover=undefined
else
  BUILD    ?= build/rel
  SANFLAGS :=
endif
BIN := $(BUILD)/bin

SUNDIALS_LIBS := -lsundials_cvodes -lsundials_nvecserial \
                 -lsundials_sunmatrixdense -lsundials_sunlinsoldense
# inih and jansson parse the INI files and take.json (lib/kip_ini.c,
# lib/kip_json.c); the fuzz build links them through LDLIBS too.  Pango
# (pangocairo) sets the plots' text (lib/kip_plot_text.c): libkip holds
# kip_plot, so every program and test links it.
PKGS          := gsl cairo pangocairo inih jansson
CPPFLAGS += -Ilib -MMD -MP -D_DEFAULT_SOURCE
# -O3, not -O2: the same floating-point operations in the same order (ISO
# C11 mode contracts no multiply-adds, and nothing here is -ffast-math), so
# the same bits out, checked on make demo's outputs; the optimizer's inner
# loops (the shooting intervals' sensitivities, the model's Jacobians)
# vectorize.  Measured: kip-optimize --method direct 4.1 -> 3.6 s on one
# thread, 3.3 -> 3.0 s on two, one sd2 iteration 30.7 -> 26.7 ms, the
# 16-start search 30.8 -> 27.4 s (tests/bench_direct.sh, bench_sd.sh).
# (-flto on top gained another 1-2 %, not worth a slower build.)
CFLAGS   ?= -O3 -g
CFLAGS   += -std=c11 -Wall -Wextra -Wshadow -Wno-unused-parameter -pthread $(SANFLAGS)
LDFLAGS  += -pthread $(SANFLAGS)
PKG_CFLAGS = $(shell pkg-config --cflags $(PKGS) 2>/dev/null)
PKG_LIBS   = $(shell pkg-config --libs $(PKGS) 2>/dev/null)
LDLIBS   += $(PKG_LIBS) $(SUNDIALS_LIBS) -lm

# kip-synth renders the synthetic takes the study's lost film is replaced by.
ALL_STAGES := synth ingest digitize smooth validate optimize report
# A stage is built once its folder holds code; a large stage keeps its
# families of files in sub-folders (optimize/: problem, sd, quasi, direct,
# commands), one level deep.
stage_src = $(wildcard $(1)/*.c $(1)/*/*.c)
STAGES   := $(foreach s,$(ALL_STAGES),$(if $(call stage_src,$(s)),$(s)))
PROGRAMS := $(STAGES:%=$(BIN)/kip-%)
# One man page per program (make man, make install).
MANPAGES := $(STAGES:%=$(BUILD)/man/kip-%.1)

# OpenCV has no C API any more: lib/video/ is the one thin extern "C" shim
# (C++), linked only into the stages that read or write video.
VIDEO_STAGES  := synth ingest digitize
VIDEO_SRC     := $(wildcard lib/video/*.cpp)
VIDEO_OBJ     := $(VIDEO_SRC:%.cpp=$(BUILD)/%.o)
LIBKIPVIDEO   := $(BUILD)/libkipvideo.a
OPENCV_CFLAGS  = $(shell pkg-config --cflags opencv4 2>/dev/null)
OPENCV_LIBS    = $(shell pkg-config --libs opencv4 2>/dev/null)
CXXFLAGS ?= -O2 -g
CXXFLAGS += -std=c++17 -Wall -Wextra $(SANFLAGS)

LIB_SRC := $(wildcard lib/*.c)
LIB_OBJ := $(LIB_SRC:%.c=$(BUILD)/%.o)
LIBKIP  := $(BUILD)/libkip.a

TEST_SRC  := $(wildcard tests/test_*.c)
TEST_BINS := $(TEST_SRC:tests/%.c=$(BUILD)/tests/%)

DEPS_STAMP := build/.deps-ok

# Quiet by default (one short line per file); make V=1 shows the commands.
ifeq ($(V),1)
  Q :=
  say = @true
else
  Q := @
  say = @printf '  %-6s %s\n' $(1) $(2)
endif

.PHONY: all check demo demo-outputs bench clean samples search takes format deps man \
        install uninstall
all: $(PROGRAMS)

# Missing Debian packages are installed (as root) before anything compiles.
$(DEPS_STAMP): scripts/install-deps.sh
	@mkdir -p $(@D)
	@scripts/install-deps.sh
	@touch $@
deps: $(DEPS_STAMP)

$(BUILD)/%.o: %.c | $(DEPS_STAMP)
	@mkdir -p $(@D)
	$(call say,CC,$<)
	$(Q)$(CC) $(CPPFLAGS) $(PKG_CFLAGS) $(CFLAGS) -c $< -o $@

$(LIBKIP): $(LIB_OBJ)
	@rm -f $@
	$(Q)$(AR) rcs $@ $^

$(BUILD)/%.o: %.cpp | $(DEPS_STAMP)
	@mkdir -p $(@D)
	$(call say,CXX,$<)
	$(Q)$(CXX) $(CPPFLAGS) $(OPENCV_CFLAGS) $(CXXFLAGS) -c $< -o $@

$(LIBKIPVIDEO): $(VIDEO_OBJ)
	@rm -f $@
	$(Q)$(AR) rcs $@ $^

# The direct method of kip-optimize solves its NLP with IPOPT (Debian's
# coinor-libipopt-dev, C interface).
IPOPT_CFLAGS = $(shell pkg-config --cflags ipopt 2>/dev/null)
IPOPT_LIBS   = $(shell pkg-config --libs ipopt 2>/dev/null)
$(BUILD)/optimize/%.o: CPPFLAGS += $(IPOPT_CFLAGS) -Ioptimize
$(BIN)/kip-optimize: LDLIBS += $(IPOPT_LIBS)

# kip-smooth runs once a take, on a few hundred samples as often as on
# thousands, and its start-up was a sixth of its bench run: GSL, the
# largest library it loads, is linked in where its static library is
# installed (Debian's libgsl-dev has it), which spares the dynamic loader
# its relocations and page faults (tests/bench_smooth.sh measures the
# start-up); elsewhere it links as the other programs do.
GSL_STATIC := $(shell $(CC) -print-file-name=libgsl.a)
ifneq ($(wildcard $(GSL_STATIC)),)
$(BIN)/kip-smooth: LDLIBS := $(filter-out -lgsl -lgslcblas,$(LDLIBS)) \
    -Wl,-Bstatic -lgsl -lgslcblas -Wl,-Bdynamic
endif

# One program per stage folder: every .c file in it, linked against lib/
# (and, for the video stages, the OpenCV shim, linked by the C++ driver).
define stage_program
$(BIN)/kip-$(1): $$(patsubst %.c,$(BUILD)/%.o,$$(call stage_src,$(1))) \
    $(if $(filter $(1),$(VIDEO_STAGES)),$(if $(VIDEO_SRC),$(LIBKIPVIDEO))) $(LIBKIP)
	@mkdir -p $$(@D)
	$$(call say,LINK,$$@)
	$$(Q)$(if $(and $(filter $(1),$(VIDEO_STAGES)),$(VIDEO_SRC)),$$(CXX) $$(LDFLAGS) $$^ $$(LDLIBS) $$(OPENCV_LIBS),$$(CC) $$(LDFLAGS) $$^ $$(LDLIBS)) -o $$@
endef
$(foreach s,$(STAGES),$(eval $(call stage_program,$(s))))

# Tests of the direct method's pieces include their sources.
$(BUILD)/tests/test_direct_hessian.o: CPPFLAGS += -Ioptimize

$(BUILD)/tests/%: $(BUILD)/tests/%.o $(LIBKIP)
	@mkdir -p $(@D)
	$(call say,LINK,$@)
	$(Q)$(CC) $(LDFLAGS) $^ $(LDLIBS) -o $@

# Tests that read or write video: tests/test_video_*.c.
$(BUILD)/tests/test_video_%: $(BUILD)/tests/test_video_%.o $(LIBKIPVIDEO) \
                             $(LIBKIP)
	@mkdir -p $(@D)
	$(call say,LINK,$@)
	$(Q)$(CXX) $(LDFLAGS) $^ $(LDLIBS) $(OPENCV_LIBS) -o $@

# tests/other_take draws takes with a renderer of its own, for the
# digitizer on film kip-synth did not make (tests/bench_other.sh).
$(BUILD)/tests/other_take: $(BUILD)/tests/other_take.o $(LIBKIPVIDEO) $(LIBKIP)
	@mkdir -p $(@D)
	$(call say,LINK,$@)
	$(Q)$(CXX) $(LDFLAGS) $^ $(LDLIBS) $(OPENCV_LIBS) -o $@

# Tests of kip-digitize's internals: tests/test_digitize_*.c include the
# stage's sources, whose tape finder calls the video shim's top-hat.
$(BUILD)/tests/test_digitize_%: $(BUILD)/tests/test_digitize_%.o \
                                $(LIBKIPVIDEO) $(LIBKIP)
	@mkdir -p $(@D)
	$(call say,LINK,$@)
	$(Q)$(CXX) $(LDFLAGS) $^ $(LDLIBS) $(OPENCV_LIBS) -o $@

# The man pages too: tests/cli/install.sh runs make install on this build;
# tests/png_edges measures the figures' PNGs for tests/cli/report_labels.sh;
# tests/other_take draws tests/cli/film_other.sh's takes.
check: $(PROGRAMS) $(TEST_BINS) $(MANPAGES) $(BUILD)/tests/png_edges \
       $(BUILD)/tests/other_take
	@KIP_BIN=$(BIN) KIP_TESTBIN=$(BUILD)/tests KIP_BUILD=$(BUILD) \
	    KIP_SANITIZE=$(SANITIZE) sh tests/run.sh

# ---- sample motions: a perturbed performer's (docs/model.md §2.3) -----------
# The torque programs are data; the motions are regenerated from them here
# and committed in data/ so that tests and the demo need no search.
# `make search` computes the sample kip-up's controls again (a minute).
samples: $(BIN)/kip-optimize
	$(BIN)/kip-optimize simulate --program data/swing.program.ini \
	    -o data/swing.sto
	$(BIN)/kip-optimize simulate --program data/kipup.program.ini \
	    -o data/kipup.sto

# The sample kip-up's controls: the minimum-time kip-up of the sample
# performer (his inertias, 85 % of the limits' strength, no stop spring
# above 200 ft-lb; data/kipup.program.ini says why), by the direct method.
search: $(BIN)/kip-optimize
	SOURCE_DATE_EPOCH=$(DEMO_EPOCH) $(BIN)/kip-optimize --method direct \
	    --I-scale 1.06,0.93,1.08 --strength 0.85 --stop-torque-max 200 \
	    -o data/kipup.controls.sto
	@rm -f data/kipup.controls.history.sto

# ---- the demo: the reduction, stage by stage --------------------------------
# Each output is a target with its inputs as prerequisites, so a second
# `make demo` does nothing and touching an input reruns only what needs it.
OUT := out
# The demo's outputs carry no clock readings (kip-optimize leaves out wall
# times, PDFs get a fixed creation date), so two runs give the same bytes
# (tests/cli/determinism.sh).
DEMO_EPOCH := 1767225600
$(OUT)/%: export SOURCE_DATE_EPOCH = $(DEMO_EPOCH)
MODEL_FILES := data/subject.ini

# ---- a take's reduction: one set of rules, for the demo and `make reduce` --
# reduce_take: ingest, digitize, smooth, validate with restarts, torques.
#   $(1) the prefix of the take's files (take.json, angles.sto, overlay.pdf,
#        overlay.png, smoothed.sto)
#   $(2) the prefix of its validation and torques (validate.sto, torques.sto)
#   $(3) the video
#   $(4) the strobe calibration clip that times it ("": the take's own
#        flashes time it)
#   $(5) the rods' calibration file ("": none; the spline's sigma from the
#        data)
#   $(6) the subject file
#   $(7) the restart times of the validation ("": one integration)
# The verdict is judged against the smoothed series' own uncertainty (200
# seeded Monte Carlo draws: the same bytes on every run); the spline is
# weighted by the rods' angle sd as the floor of the claimed sd (kip-smooth
# reads it from the calibration file, checks it against the residuals and
# widens it where they show more; its header says how much).
comma := ,
define reduce_take
$(1)take.json: $(3) $(4) $$(BIN)/kip-ingest
	@mkdir -p $$(@D)
	@echo "kip-ingest    $(3), timed by $(if $(4),the strobe calibration clip $(4),its own flashes)"
	@$$(BIN)/kip-ingest $(3) --strobe-hz $$(STROBE_HZ) \
	    $(if $(4),--calibration $(4)) -o $$@

# One run writes the angles, the overlay PDF and the report's PNG sample
# of it (grouped targets: make runs the recipe once for all three).
$(1)angles.sto $(1)overlay.pdf $(1)overlay.png &: $(1)take.json \
    $$(BIN)/kip-digitize
	@echo "kip-digitize  tapes to angles (overlay: $(1)overlay.pdf)"
	@$$(BIN)/kip-digitize $(1)take.json --overlay $(1)overlay.pdf \
	    --overlay-png $(1)overlay.png $$(if $$(FACING),--facing $$(FACING)) \
	    $$(if $$(TAPES),--tapes $$(TAPES)) -o $(1)angles.sto

$(1)smoothed.sto: $(1)angles.sto $(5) $$(BIN)/kip-smooth
	@echo "kip-smooth    quintic spline$(if $(5),$$(comma) the rods' sd as the floor of the claim), with error bars"
	@$$(BIN)/kip-smooth $$< --columns phi,theta,psi \
	    $(if $(5),--calibration $(5)) -o $$@

$(2)validate.sto: $(1)smoothed.sto $(6) $$(BIN)/kip-validate
	@echo "kip-validate  $(1)smoothed.sto, $(if $(7),restarted at $(7) s,one integration), within its uncertainty"
	@$$(BIN)/kip-validate $$< --model $(6) $(if $(7),--restart $(7)) -o $$@

# Inverse dynamics: the shoulder and hip torques the take's motion needs.
$(2)torques.sto: $(1)smoothed.sto $(6) data/limits.ini $$(BIN)/kip-validate
	@echo "kip-validate  torques: $(1)smoothed.sto by inverse dynamics"
	@$$(BIN)/kip-validate torques $$< --model $(6) -o $$@
endef

# rods_calib: the digitizing's angle sd, as the study measured it: static
# rods fixed to the bar at known angles (degrees, $(3)), filmed and
# digitized like the tapes; the clip ($(2)) is timed by its own flashes
# (only the angles matter).  $(1): the prefix of its files (.json, .ini,
# .txt: the table kip-digitize calibrate prints).
define rods_calib
$(1)json: $(2) $$(BIN)/kip-ingest
	@mkdir -p $$(@D)
	@$$(BIN)/kip-ingest $$< --strobe-hz $$(STROBE_HZ) -o $$@

$(1)ini: $(1)json $$(BIN)/kip-digitize
	@echo "kip-digitize  calibrate: the rods' angle sd ($(2), rods at $(3) deg)"
	@$$(BIN)/kip-digitize calibrate $$< --rods $(3) -o $$@ >$(1)txt
endef

# Ch. 2.4: the film of the kip-up, timed by the strobe calibration clip,
# digitized, smoothed, and validated like the thesis's Figure 7: the same
# rules as `make reduce`, under the demo's names (out/kipup.*).
STROBE_HZ := 13.44
DEMO_RESTARTS := 0.6,1.2,1.8
$(eval $(call reduce_take,$(OUT)/kipup.,$(OUT)/kipup.film.,data/kipup.take.avi,data/strobe.calib.avi,$(OUT)/rods.calib.ini,$(MODEL_FILES),$(DEMO_RESTARTS)))

# The rods' 2 s clip is rendered here (about a second; at 0.5 MB it is not
# worth shipping).
RODS_DEG := 10,-35,60,-80
$(OUT)/rods.calib.avi $(OUT)/rods.calib.truth.sto &: data/scene.ini \
    data/subject.ini $(BIN)/kip-synth
	@mkdir -p $(@D)
	@echo "kip-synth     static rods at $(RODS_DEG) deg, 2 s"
	@$(BIN)/kip-synth --rods $(RODS_DEG) --duration 2 --scene data/scene.ini \
	    -o $(OUT)/rods.calib.avi
$(eval $(call rods_calib,$(OUT)/rods.calib.,$(OUT)/rods.calib.avi,$(RODS_DEG)))

# The swing's film (32 frames/s; its lamp is in the take, which times
# itself), reduced by the same rules and judged in one integration (no
# restarts: the thesis's Figure 6).
$(eval $(call reduce_take,$(OUT)/swing.,$(OUT)/swing.film.,data/swing.take.avi,,$(OUT)/rods.calib.ini,$(MODEL_FILES),))

# Regenerates the shipped takes (kip-synth; a few seconds).
takes: $(BIN)/kip-synth
	$(BIN)/kip-synth data/kipup.sto --scene data/scene.ini \
	    -o data/kipup.take.avi
	$(BIN)/kip-synth data/swing.sto --scene data/scene.ini \
	    --frame-rate 32 -o data/swing.take.avi
	$(BIN)/kip-synth --lamp-only --duration 10 --scene data/scene.ini \
	    -o data/strobe.calib.avi

# Ch. 2.5, Figure 6: the swing, one continuous integration.
$(OUT)/swing.validate.sto: data/swing.sto $(MODEL_FILES) $(BIN)/kip-validate
	@mkdir -p $(@D)
	@echo "kip-validate  swing: one continuous integration"
	@$(BIN)/kip-validate data/swing.sto --model data/subject.ini -o $@

# Ch. 2.5, Figure 7: the kip-up, without and with restarts.
$(OUT)/kipup.validate.sto: data/kipup.sto $(MODEL_FILES) $(BIN)/kip-validate
	@mkdir -p $(@D)
	@echo "kip-validate  kip-up: one continuous integration"
	@$(BIN)/kip-validate data/kipup.sto --model data/subject.ini -o $@

$(OUT)/kipup.restarts.validate.sto: data/kipup.sto $(MODEL_FILES) \
                                    $(BIN)/kip-validate
	@mkdir -p $(@D)
	@echo "kip-validate  kip-up: restarted at 0.6, 1.2, 1.8 s"
	@$(BIN)/kip-validate data/kipup.sto --model data/subject.ini \
	    --restart 0.6,1.2,1.8 -o $@

# Ch. 3.7.3, Figure 10: quasilinearization on the example problem.
QUASI_TF := 2.25 2.05 2.005
QUASI_EXAMPLE := $(QUASI_TF:%=$(OUT)/quasi.example.%.sto)
$(OUT)/quasi.example.%.sto: $(BIN)/kip-optimize
	@mkdir -p $(@D)
	@echo "kip-optimize  quasilinearization, example problem, t_f = $*"
	@$(BIN)/kip-optimize --method quasi --problem example --intervals 25 \
	    --tf $* -o $@

# Ch. 3.8, Figure 12: steepest descent (Formulation 2) on the example
# (a fraction of a second), with its convergence history.
$(OUT)/sd2.example.sto $(OUT)/sd2.example.history.sto &: $(BIN)/kip-optimize
	@mkdir -p $(@D)
	@echo "kip-optimize  steepest descent (sd2), example problem"
	@$(BIN)/kip-optimize --method sd2 --problem example \
	    -o $(OUT)/sd2.example.sto

# Ch. 3.8: the minimum-time kip-up, Table 1, by steepest descent
# (Formulations 2 and 3).  Each run also writes, beside the solution, its
# convergence history, its starting guess and its first iterate meeting the
# boundary conditions (Figures 13, 14): a pattern rule with several targets
# makes all four in one run.
MINTIME_METHODS := sd2 sd3
MINTIME := $(MINTIME_METHODS:%=$(OUT)/mintime.%.sto)
MINTIME_SIDES := $(foreach m,$(MINTIME_METHODS),\
    $(foreach s,history initial feasible,$(OUT)/mintime.$(m).$(s).sto))
#
# With the shoulder stop as printed, Table 1's initial state lies inside
# the stop, and steepest descent from the sample kip-up's torques stalls in
# a local minimum of the terminal error; it starts from a kip-up instead:
# the direct method's with every joint-stop spring within 200 ft-lb (a
# solution of its own too, beyond the thesis: the stops held as a body can
# hold them).
$(OUT)/mintime.stops200.sto $(OUT)/mintime.stops200.history.sto &: \
    data/table1.ini data/limits.ini data/subject.ini $(BIN)/kip-optimize
	@mkdir -p $(@D)
	@echo "kip-optimize  minimum-time kip-up, --method direct --stop-torque-max 200"
	@$(BIN)/kip-optimize --method direct --stop-torque-max 200 \
	    -o $(OUT)/mintime.stops200.sto

$(OUT)/mintime.sd2.sto $(OUT)/mintime.sd2.history.sto \
$(OUT)/mintime.sd2.initial.sto $(OUT)/mintime.sd2.feasible.sto &: \
    $(OUT)/mintime.stops200.sto data/table1.ini data/limits.ini \
    data/subject.ini $(BIN)/kip-optimize
	@echo "kip-optimize  minimum-time kip-up, --method sd2 (from the stops200 kip-up)"
	@$(BIN)/kip-optimize --method sd2 --sd guess=$(OUT)/mintime.stops200.sto \
	    -o $(OUT)/mintime.sd2.sto

# Formulation 3 goes on from Formulation 2's solution, as the thesis
# verified the one by the other (sd3 alone would first redo sd2's run).
$(OUT)/mintime.sd3.sto $(OUT)/mintime.sd3.history.sto \
$(OUT)/mintime.sd3.initial.sto $(OUT)/mintime.sd3.feasible.sto &: \
    $(OUT)/mintime.sd2.sto data/table1.ini data/limits.ini data/subject.ini \
    $(BIN)/kip-optimize
	@echo "kip-optimize  minimum-time kip-up, --method sd3 (from sd2's solution)"
	@$(BIN)/kip-optimize --method sd3 --sd guess=$(OUT)/mintime.sd2.sto \
	    -o $(OUT)/mintime.sd3.sto

# Beyond the thesis: the certified solution, by the direct method
# (multiple shooting on the exact model), from three starts: collocation's
# guess, the sample kip-up motion (its performer's own minimum-time kip-up) and
# sd2's solution.  They end in different local minima; the output is the
# best and its header lists all three (the longest step of the demo after
# sd2; tests/bench_direct.sh times the method).
DIRECT_STARTS := collocation data/kipup.sto $(OUT)/mintime.sd2.sto
$(OUT)/mintime.direct.sto $(OUT)/mintime.direct.history.sto &: \
    $(filter-out collocation,$(DIRECT_STARTS)) \
    data/table1.ini data/limits.ini data/subject.ini $(BIN)/kip-optimize
	@mkdir -p $(@D)
	@echo "kip-optimize  minimum-time kip-up, --method direct (certified; starts: $(DIRECT_STARTS))"
	@$(BIN)/kip-optimize --method direct $(DIRECT_STARTS:%=--guess %) \
	    -o $(OUT)/mintime.direct.sto
MINTIME += $(OUT)/mintime.direct.sto $(OUT)/mintime.stops200.sto
MINTIME_SIDES += $(OUT)/mintime.direct.history.sto \
                 $(OUT)/mintime.stops200.history.sto

# Beyond the thesis: the minimum time against the largest torque a stop's
# spring may carry, from what Table 1's initial state already carries
# (195 ft-lb) to no bound, each run going on from the one before
# (scripts/stop-study.sh; the report's stop-torque figure).
STOP_STUDY_T := 196,200,300,500,800,none
$(OUT)/stop-study.tsv: scripts/stop-study.sh data/table1.ini data/limits.ini \
    data/subject.ini $(BIN)/kip-optimize
	@mkdir -p $(@D)
	@echo "kip-optimize  the minimum time against the stop-torque bound, T = $(STOP_STUDY_T) ft-lb"
	@sh scripts/stop-study.sh $(BIN)/kip-optimize $(OUT) $(STOP_STUDY_T) \
	    2>$(OUT)/stop-study.log

DEMO_INPUTS := $(OUT)/swing.validate.sto $(OUT)/kipup.validate.sto \
               $(OUT)/kipup.restarts.validate.sto $(QUASI_EXAMPLE) \
               $(OUT)/sd2.example.sto $(OUT)/sd2.example.history.sto \
               $(MINTIME) $(MINTIME_SIDES) $(OUT)/stop-study.tsv
# The film's figures (5, 6, 7, the overlay sample, the table of errors):
# the kip-up's and the swing's takes, digitized and validated; the truth
# file is the synthetic take's, found beside its video.
FILM_INPUTS := $(OUT)/kipup.take.json $(OUT)/kipup.angles.sto \
               $(OUT)/kipup.overlay.png $(OUT)/kipup.smoothed.sto \
               $(OUT)/kipup.film.validate.sto $(OUT)/rods.calib.ini \
               $(OUT)/swing.angles.sto $(OUT)/swing.film.validate.sto \
               data/kipup.take.truth.sto

# Ch. 2.5 and 3: the report.
# The biomechanics pages (report/figures_body.c) add the take's torques,
# Table 1 and the thesis's numbers.
$(OUT)/report.pdf: $(DEMO_INPUTS) $(FILM_INPUTS) data/kipup.sto \
                   $(OUT)/kipup.film.torques.sto data/table1.ini \
                   data/thesis.numbers.ini \
                   data/limits.ini data/subject.ini $(BIN)/kip-report
	@echo "kip-report    $@ (PNGs in $(OUT)/figures)"
	@$(BIN)/kip-report --dir $(OUT) --png-dir $(OUT)/figures -o $@

# `make demo` runs its independent steps side by side on every core (the
# film's reductions beside the optimizer's runs, which share no inputs),
# unless make was given its own -j.
NPROC := $(shell nproc 2>/dev/null || echo 1)
demo_jobs = $(if $(filter -j%,$(MAKEFLAGS)),,-j$(NPROC))
demo:
	@$(MAKE) --no-print-directory $(demo_jobs) demo-outputs

demo-outputs: $(OUT)/report.pdf $(OUT)/kipup.film.torques.sto \
      $(OUT)/swing.film.validate.sto
	@sh scripts/headline.sh $(OUT)/swing.validate.sto \
	    $(OUT)/kipup.validate.sto $(OUT)/kipup.restarts.validate.sto

# take_report: a reduced take's report, kip-report --take-only on its
# files.  $(1) the take's directory, $(2) the subject file, $(3) the rods'
# calibration file ("": none).
define take_report
$(1)/report.pdf: $(addprefix $(1)/,take.json angles.sto overlay.png \
    smoothed.sto validate.sto torques.sto) $(3) $(2) data/kipup.sto \
    data/limits.ini data/thesis.numbers.ini $$(BIN)/kip-report
	@echo "kip-report    $$@ (--take-only)"
	@$$(BIN)/kip-report --take-only --dir $(1) \
	    --take $(1)/take.json --angles $(1)/angles.sto \
	    --overlay-png $(1)/overlay.png \
	    --smoothed $(1)/smoothed.sto \
	    --film-validate $(1)/validate.sto \
	    --rods-calib $(1)/rods.calib.ini --torques $(1)/torques.sto \
	    --subject $(2) -o $$@
endef

# ---- your own take: make reduce TAKE=... ------------------------------------
#   make reduce TAKE=film/kip03.avi STROBE_HZ=13.44 [SUBJECT=data/subject.ini]
#               [CALIB=film/strobe.avi] [RODS=film/rods.avi RODS_DEG=10,-35,60,-80]
#               [RESTARTS=0.6,1.2,1.8] [FACING=left] [TAPES=dark] [OUT=out]
# reduces one take (any video OpenCV reads: MJPG AVI, a phone's H.264
# MP4, a directory of images) by the demo's rules into $(OUT)/kip03/ (the
# video's name without its extension): take.json, angles.sto, overlay.pdf,
# overlay.png, smoothed.sto, validate.sto (with restarts), torques.sto
# (kip-validate torques) and report.pdf (kip-report --take-only: the
# figures of the take, and a notes page naming those it leaves out, the
# optimizer's).  Without CALIB the take times itself from its own flashes;
# with RODS a rods calibration take (rods at RODS_DEG degrees) is digitized
# by kip-digitize calibrate and its angle sd weights the spline.  FACING=left
# for film taken from the performer's other side, TAPES=dark for tapes
# darker than the body (kip-digitize --facing, --tapes).  Each
# output is a target with its inputs as prerequisites: a second run does
# nothing.
.PHONY: reduce
SUBJECT  ?= $(MODEL_FILES)
RESTARTS ?= $(DEMO_RESTARTS)
ifdef TAKE
REDUCE := $(OUT)/$(basename $(notdir $(TAKE)))
REDUCE_RODS := $(if $(RODS),$(REDUCE)/rods.calib.ini)
$(eval $(call reduce_take,$(REDUCE)/,$(REDUCE)/,$(TAKE),$(CALIB),$(REDUCE_RODS),$(SUBJECT),$(RESTARTS)))
ifdef RODS
$(eval $(call rods_calib,$(REDUCE)/rods.calib.,$(RODS),$(RODS_DEG)))
endif
$(eval $(call take_report,$(REDUCE),$(SUBJECT),$(REDUCE_RODS)))
reduce: $(REDUCE)/report.pdf
else
reduce:
	@echo "make reduce: give the take: TAKE=path/to/take.avi STROBE_HZ=F" >&2
	@exit 2
endif

# ---- a study: make study STUDY=study.ini ------------------------------------
#   make -j2 study STUDY=study.ini [OUT=out]
# reduces every take the study file lists ([take NAME] sections with the
# keys of make reduce: video, strobe_hz, subject, calib, rods, rods_deg,
# restarts, facing, tapes) into $(OUT)/NAME/ by the rules of make reduce, in
# parallel under -j and incrementally, then draws $(OUT)/study/summary.pdf
# comparing them.
# kip-report study checks the study file and writes the takes into a
# makefile fragment, $(OUT)/study/study.mk, which make includes (and makes
# again, then restarts, when the study file changes; a take whose settings
# changed is reduced again, the others not); the rules are instantiated
# from it here.  A take's strobe frequency is a target-specific
# STROBE_HZ on its take.json (and its rods' clip), which the rules read
# when they run.  The minimum time per subject is not part of it (a solve
# takes about 20 s).
.PHONY: study
ifdef STUDY
STUDY_MK := $(OUT)/study/study.mk
$(STUDY_MK): $(STUDY) $(BIN)/kip-report
	@$(BIN)/kip-report study $(STUDY) --dir $(OUT) -o $@
include $(STUDY_MK)
study_val = $(or $(STUDY_$(1)_$(2)),$(3))
study_rods = $(if $(STUDY_$(1)_RODS),$(OUT)/$(1)/rods.calib.ini)
# A take's settings (kip-report study rewrites $(OUT)/study/NAME.settings
# only when they change): a changed setting reruns that take alone.
define study_take
$(OUT)/$(1)/take.json $(OUT)/$(1)/rods.calib.json: \
    STROBE_HZ := $(STUDY_$(1)_STROBE_HZ)
$(OUT)/$(1)/take.json $(OUT)/$(1)/rods.calib.json: $(OUT)/study/$(1).settings
$(addprefix $(OUT)/$(1)/,angles.sto overlay.pdf overlay.png): \
    FACING := $(STUDY_$(1)_FACING)
$(addprefix $(OUT)/$(1)/,angles.sto overlay.pdf overlay.png): \
    TAPES := $(STUDY_$(1)_TAPES)
endef
$(foreach t,$(STUDY_TAKES),\
  $(eval $(call study_take,$(t)))\
  $(eval $(call reduce_take,$(OUT)/$(t)/,$(OUT)/$(t)/,$(STUDY_$(t)_VIDEO),$(STUDY_$(t)_CALIB),$(call study_rods,$(t)),$(call study_val,$(t),SUBJECT,$(MODEL_FILES)),$(call study_val,$(t),RESTARTS,$(DEMO_RESTARTS)))) \
  $(if $(STUDY_$(t)_RODS),$(eval $(call rods_calib,$(OUT)/$(t)/rods.calib.,$(STUDY_$(t)_RODS),$(call study_val,$(t),RODS_DEG,$(RODS_DEG))))) \
  $(eval $(call take_report,$(OUT)/$(t),$(call study_val,$(t),SUBJECT,$(MODEL_FILES)),$(call study_rods,$(t)))))
STUDY_REPORTS := $(STUDY_TAKES:%=$(OUT)/%/report.pdf)
$(OUT)/study/summary.pdf: $(STUDY_MK) $(foreach t,$(STUDY_TAKES),\
    $(addprefix $(OUT)/$(t)/,take.json angles.sto smoothed.sto validate.sto)) \
    $(BIN)/kip-report
	@echo "kip-report    $@ (the study's $(words $(STUDY_TAKES)) takes)"
	@$(BIN)/kip-report summary $(STUDY) --dir $(OUT) -o $@
study: $(STUDY_REPORTS) $(OUT)/study/summary.pdf
else
study:
	@echo "make study: give the study file: STUDY=study.ini" >&2
	@exit 2
endif

# The README's figures (docs/figures, committed): three of the report's
# pages at 96 dpi, drawn again from the demo's outputs.
DOC_FIGURES := fig05 fig16 sticks
.PHONY: docs-figures
docs-figures: $(OUT)/report.pdf
	@mkdir -p docs/figures
	@$(BIN)/kip-report --dir $(OUT) --png-dir $(OUT)/figures-96 --png-dpi 96 \
	    -o $(OUT)/report-96.pdf
	@cp $(DOC_FIGURES:%=$(OUT)/figures-96/%.png) docs/figures/
	@echo "docs/figures: $(DOC_FIGURES:%=%.png)"

# tests/coverage.c measures the error bars of a smoothed take against its
# truth for tests/bench_coverage.sh; tests/other_take draws the takes of
# tests/bench_other.sh.
bench: $(PROGRAMS) $(BUILD)/tests/coverage $(BUILD)/tests/other_take
	@KIP_BIN=$(BIN) KIP_TESTBIN=$(BUILD)/tests sh tests/bench.sh

# ---- hardening: fuzzing every parser ----------------------------------------
# `make fuzz [FUZZ_SECONDS=60]` runs every parser's fuzz target
# (tests/fuzz/fuzz_*.c) under libFuzzer with ASan + UBSan for FUZZ_SECONDS
# each and prints the executions per target; a crash, hang, leak or broken
# promise fails it (tests/fuzz/run.sh).  libFuzzer needs clang's coverage
# instrumentation, so lib/ (and the two parsers that live in stages) are
# compiled again with clang into $(BUILD)/fuzz/, not taken from libkip.a.
.PHONY: fuzz
FUZZ_SECONDS ?= 60
FUZZ_CC      ?= clang
FUZZ_FLAGS   := -g -O1 -fno-omit-frame-pointer -fsanitize=address,undefined \
                -fno-sanitize-recover=undefined
FUZZ_TARGETS := $(patsubst tests/fuzz/fuzz_%.c,%,$(wildcard tests/fuzz/fuzz_*.c))
FUZZ_LIBOBJ  := $(LIB_SRC:%.c=$(BUILD)/fuzz/%.o)
FUZZ_EXTRA_bc    := $(BUILD)/fuzz/optimize/problem/ocp.o
FUZZ_EXTRA_scene := $(BUILD)/fuzz/synth/scene.o

$(BUILD)/fuzz/%.o: %.c | $(DEPS_STAMP)
	@mkdir -p $(@D)
	$(call say,FUZZCC,$<)
	$(Q)$(FUZZ_CC) $(CPPFLAGS) -DKIP_FUZZ_LIBFUZZER $(PKG_CFLAGS) -std=c11 \
	    $(FUZZ_FLAGS) -fsanitize=fuzzer-no-link -c $< -o $@

define fuzz_program
$(BUILD)/fuzz/fuzz_$(1): $(BUILD)/fuzz/tests/fuzz/fuzz_$(1).o \
    $(FUZZ_EXTRA_$(1)) $(FUZZ_LIBOBJ)
	$$(call say,LINK,$$@)
	$$(Q)$$(FUZZ_CC) $$(FUZZ_FLAGS) -fsanitize=fuzzer $$^ $$(LDLIBS) -o $$@
endef
$(foreach t,$(FUZZ_TARGETS),$(eval $(call fuzz_program,$(t))))

fuzz: $(FUZZ_TARGETS:%=$(BUILD)/fuzz/fuzz_%)
	@FUZZ_SECONDS=$(FUZZ_SECONDS) sh tests/fuzz/run.sh $(BUILD)/fuzz \
	    $(FUZZ_TARGETS)

# ---- hardening: the demo's stages under valgrind ----------------------------
# `make valgrind`: every demo stage once under memcheck (tests/valgrind.sh),
# on the inputs of a demo run into $(BUILD)/valgrind/demo; a definite leak or
# a memory error fails it; suppressions are third-party only
# (tests/valgrind.supp).  The shim lets valgrind load libhwy (OpenCV's
# libjxl) on CPUs that hide rdtscp (tests/valgrind_hwy.c).
.PHONY: valgrind
VALGRIND_SHIM := $(BUILD)/valgrind/hwy_shim.so
$(VALGRIND_SHIM): tests/valgrind_hwy.c
	@mkdir -p $(@D)
	$(Q)$(CC) -shared -fPIC -O2 $< -o $@
valgrind: $(PROGRAMS) $(VALGRIND_SHIM)
	@[ "$(SANITIZE)" != 1 ] || { echo "valgrind: not with SANITIZE=1" >&2; exit 2; }
	@$(MAKE) --no-print-directory demo OUT=$(BUILD)/valgrind/demo
	@sh tests/valgrind.sh $(BIN) $(BUILD)/valgrind/demo $(BUILD)/valgrind/run \
	    $(abspath $(VALGRIND_SHIM))

# make check replays the kept fuzz inputs (tests/test_fuzz_regress.c) in the
# normal build, with the two stage parsers it fuzzes.
$(BUILD)/tests/test_fuzz_regress: $(BUILD)/tests/test_fuzz_regress.o \
    $(BUILD)/optimize/problem/ocp.o $(BUILD)/synth/scene.o $(LIBKIP)
	@mkdir -p $(@D)
	$(call say,LINK,$@)
	$(Q)$(CC) $(LDFLAGS) $^ $(LDLIBS) -o $@
-include $(wildcard $(BUILD)/fuzz/*/*.d $(BUILD)/fuzz/*/*/*.d $(BUILD)/fuzz/*/*/*/*.d)

# ---- installing: make install [PREFIX=/usr/local] [DESTDIR=] ---------------
# The GNU conventions: PREFIX where the programs will live, DESTDIR a staging
# root prepended at install time only (for packaging).  Each program gets a
# man page made from its own --help by help2man, so the two never disagree;
# the default inputs (the sample subject, the limits, Table 1, ...) go to
# PREFIX/share/kipup, where the installed programs look when ./data/ has no
# such file (lib/kip_cli.c, kip_cli_data), and the docs to
# PREFIX/share/doc/kipup.
PREFIX  ?= /usr/local
BINDIR  ?= $(PREFIX)/bin
DATADIR ?= $(PREFIX)/share/kipup
DOCDIR  ?= $(PREFIX)/share/doc/kipup
MAN1DIR ?= $(PREFIX)/share/man/man1
INSTALL_DATA_FILES := $(wildcard data/*.ini) data/kipup.sto data/swing.sto \
    data/kipup.controls.sto
INSTALL_DOCS := README.md $(wildcard docs/*.md)

MAN_NAME_synth    := render a synthetic take of a kip-up, with its truth file
MAN_NAME_ingest   := time a take by its strobe flashes; a subject's link model
MAN_NAME_digitize := measure phi, theta and psi from the tapes of a take
MAN_NAME_smooth   := smooth and differentiate series, with error bars
MAN_NAME_validate := test the three-link model against a measured motion
MAN_NAME_optimize := the minimum-time kip-up, and the model's simulation
MAN_NAME_report   := draw the kipup report (PDF) and its figures

# kip-optimize's subcommands have their own --help: the page carries them.
$(BUILD)/man/kip-optimize.h2m: $(BIN)/kip-optimize
	@mkdir -p $(@D)
	@{ for c in simulate search; do \
	     printf '[COMMAND %s]\n.nf\n' "$$(echo $$c | tr a-z A-Z)"; \
	     $< $$c --help | sed 's/^[.\x27]/\\\&&/; s/\\/\\e/g'; \
	     printf '.fi\n'; \
	   done; } >$@.tmp && mv $@.tmp $@
$(BUILD)/man/kip-optimize.1: $(BUILD)/man/kip-optimize.h2m

$(BUILD)/man/kip-%.1: $(BIN)/kip-% scripts/see-also.h2m
	@mkdir -p $(@D)
	$(call say,MAN,$@)
	$(Q)help2man --no-info --section=1 --name="$(MAN_NAME_$*)" \
	    $(addprefix --include=,$(filter %.h2m,$^)) --output=$@.tmp $< \
	    && mv $@.tmp $@
man: $(MANPAGES)

install: $(PROGRAMS) $(MANPAGES)
	install -d $(DESTDIR)$(BINDIR) $(DESTDIR)$(MAN1DIR) $(DESTDIR)$(DATADIR) \
	    $(DESTDIR)$(DOCDIR)
	install -m 755 $(PROGRAMS) $(DESTDIR)$(BINDIR)/
	install -m 644 $(MANPAGES) $(DESTDIR)$(MAN1DIR)/
	install -m 644 $(INSTALL_DATA_FILES) $(DESTDIR)$(DATADIR)/
	install -m 644 $(INSTALL_DOCS) $(DESTDIR)$(DOCDIR)/

uninstall:
	rm -f $(PROGRAMS:$(BIN)/%=$(DESTDIR)$(BINDIR)/%) \
	    $(MANPAGES:$(BUILD)/man/%=$(DESTDIR)$(MAN1DIR)/%) \
	    $(INSTALL_DATA_FILES:data/%=$(DESTDIR)$(DATADIR)/%) \
	    $(addprefix $(DESTDIR)$(DOCDIR)/,$(notdir $(INSTALL_DOCS)))
	-rmdir $(DESTDIR)$(DATADIR) $(DESTDIR)$(DOCDIR) 2>/dev/null

format:
	clang-format -i lib/*.[ch] $(VIDEO_SRC) lib/video/*.h \
	    $(foreach s,$(STAGES),$(wildcard $(s)/*.[ch] $(s)/*/*.[ch])) \
	    tests/*.[ch] tests/fuzz/*.[ch]

clean:
	rm -rf build out

-include $(LIB_OBJ:.o=.d) $(VIDEO_OBJ:.o=.d) $(TEST_BINS:=.d) \
	$(foreach s,$(STAGES),$(patsubst %.c,$(BUILD)/%.d,$(call stage_src,$(s))))
