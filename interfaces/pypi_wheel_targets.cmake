# Included by the interface packages here. The PyPI wheels' generated-Python CMake targets list
# the include folders of the machine they were built on (/opt/python/cp311-cp311/...,
# ENVIRONMENT.md "Interface packages"), and CMake stops on a missing path:
# fix_pypi_wheel_targets(pkg ...) points each package's target at this venv's Python and numpy
# headers.
find_package(Python3 REQUIRED COMPONENTS Interpreter Development.Module NumPy)
function(fix_pypi_wheel_targets)
  foreach(_pkg ${ARGN})
    set(_target ${_pkg}::${_pkg}__rosidl_generator_py)
    if(TARGET ${_target})
      set_target_properties(${_target} PROPERTIES
        INTERFACE_INCLUDE_DIRECTORIES "${Python3_INCLUDE_DIRS};${Python3_NumPy_INCLUDE_DIRS}")
    endif()
  endforeach()
endfunction()
