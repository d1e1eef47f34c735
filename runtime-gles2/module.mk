# runtime-gles2/ — rules added by its owner.
