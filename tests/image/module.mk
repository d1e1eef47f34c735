# tests/image — libvdi_image unit tests, and `vdi diff` against ImageMagick
# and scikit-image (skipped when those are absent).
$(TBIN)/test_image: $(OBJ)/tests/image/test_image.o $(IMAGE_LIB)
	@mkdir -p $(dir $@)
	$(CC) $(LDFLAGS) -o $@ $^ $(IMAGE_LDLIBS)

UNIT_TESTS += $(TBIN)/test_image
# Against independent implementations (they skip when those are absent).
UNIT_TESTS += tests/image/test_diff_skimage.sh tests/image/test_diff_magick.sh
