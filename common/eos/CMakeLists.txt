# Equation of state of adhesive loose packings, docs/physics.md (6): pure numerics, standard library only.
add_library(adh_eos STATIC
  branch.cpp
  numerics.cpp
  phase_diagram.cpp
  fit.cpp)
# CMAKE_CURRENT_SOURCE_DIR/.. is ${CMAKE_SOURCE_DIR}/common in the project, and stays right
# when the module is built from a stand-alone top level.
target_include_directories(adh_eos PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/..)
target_compile_features(adh_eos PUBLIC cxx_std_20)
