"""The averaging, storing and printing fixes (ave/atom, ave/spatial, ave/histo, store/force,
store/state, print): their classes under the engine's fix protocol (average.py, store.py).
Their deck words and LIGGGHTS 3.8's checks are in interp/ (ave_atom, ave_spatial, ave_histo,
store_fixes), which hand each fix the reader of its c_/f_/v_ inputs; their arithmetic and file
formats are output/spatial_average.py and output/histogram.py."""
