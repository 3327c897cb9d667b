# One sub-folder per module, each with its own CMakeLists.txt.
adh_add_module_subdirectories()
