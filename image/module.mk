# image/ — rules added by its owner.
