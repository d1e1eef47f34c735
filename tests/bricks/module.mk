# tests/bricks/ — partial VDIs, their merge and vdi-mpi (spec §15):
# `vdi encode --brick` and `vdi merge` end to end (both passes, about 6 s
# alone), the merge and the k-d split on synthetic data (test_bricks), and
# vdi-mpi under mpirun (normal pass only: about 60 s on 2 shared cores).
$(TBIN)/test_bricks: $(OBJ)/tests/bricks/test_bricks.o $(ENCODER_LIB) $(FORMAT_LIB)
	@mkdir -p $(dir $@)
	$(CC) $(LDFLAGS) -o $@ $< $(ENCODER_LIB) $(FORMAT_LIB) $(ENCODER_LDLIBS) $(FORMAT_LDLIBS)

UNIT_TESTS += $(TBIN)/test_bricks tests/bricks/test_brick_cli.sh tests/bricks/test_mpi.sh
