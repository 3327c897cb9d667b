# One sub-folder per module; each has its own CMakeLists.txt.
file(GLOB _subdirs LIST_DIRECTORIES true ${CMAKE_CURRENT_SOURCE_DIR}/*)
foreach(sub ${_subdirs})
  get_filename_component(_name ${sub} NAME)
  if(IS_DIRECTORY ${sub} AND EXISTS ${sub}/CMakeLists.txt AND NOT _name IN_LIST ADH_SKIP_MODULES)
    add_subdirectory(${sub})
  endif()
endforeach()
