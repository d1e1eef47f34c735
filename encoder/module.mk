# encoder/ — rules added by its owner.
