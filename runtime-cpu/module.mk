# runtime-cpu/ — rules added by its owner.
