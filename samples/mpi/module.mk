# samples/mpi/ — vdi-mpi, the encoder across MPI ranks. The only program
# that links MPI; skipped with one line when $(MPICC) is not installed
# (Debian: openmpi-bin libopenmpi-dev).
MPICC ?= mpicc
HAVE_MPICC := $(shell command -v $(MPICC) >/dev/null 2>&1 && echo 1)
# mpicc wraps the native compiler: a cross build (make cross) leaves vdi-mpi out.
MPICC_TARGET := $(if $(HAVE_MPICC),$(shell $(MPICC) -dumpmachine 2>/dev/null))

ifeq ($(HAVE_MPICC)$(MPICC_TARGET),1$(CC_TARGET))
VDI_MPI_OBJ := $(OBJ)/samples/mpi/vdi_mpi.o $(OBJ)/samples/vdi/cli.o \
               $(OBJ)/samples/vdi/encode_brick.o
$(OBJ)/samples/mpi/vdi_mpi.o: samples/mpi/vdi_mpi.c
	@mkdir -p $(dir $@)
	$(MPICC) $(CPPFLAGS) -Isamples/vdi $(CFLAGS) -MMD -MP -c $< -o $@

$(BIN)/vdi-mpi: $(VDI_MPI_OBJ) $(ENCODER_LIB) $(FORMAT_LIB)
	@mkdir -p $(dir $@)
	$(MPICC) $(LDFLAGS) -o $@ $(VDI_MPI_OBJ) $(ENCODER_LIB) $(FORMAT_LIB) \
	    $(ENCODER_LDLIBS) $(FORMAT_LDLIBS)

ALL_TARGETS += $(BIN)/vdi-mpi
else ifeq ($(HAVE_MPICC),1)
$(info vdi-mpi: not built for $(CC_TARGET) ($(MPICC) builds for $(MPICC_TARGET)))
else
$(info vdi-mpi: not built ($(MPICC) not found; Debian packages openmpi-bin libopenmpi-dev))
endif
