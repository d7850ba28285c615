# The Python extension module clshade._core (nanobind), built by `pip install .` through
# scikit-build-core (pyproject.toml), which installs the component "python" only: the wheel holds
# the module and the package in python/clshade/, not the C++ library or its headers.
find_package(Python 3.9 REQUIRED COMPONENTS Interpreter Development.Module)
if(NOT nanobind_DIR)
  # nanobind is a build requirement (pyproject.toml), so the interpreter knows where it is.
  execute_process(COMMAND "${Python_EXECUTABLE}" -m nanobind --cmake_dir
    OUTPUT_VARIABLE nanobind_cmake_dir OUTPUT_STRIP_TRAILING_WHITESPACE
    RESULT_VARIABLE nanobind_found)
  if(NOT nanobind_found EQUAL 0)
    message(FATAL_ERROR "CLSHADE_BUILD_PYTHON: ${Python_EXECUTABLE} cannot import nanobind "
      "(pip install . installs it as a build requirement)")
  endif()
  set(nanobind_DIR "${nanobind_cmake_dir}")
endif()
find_package(nanobind CONFIG REQUIRED)

# NB_STATIC: nanobind's runtime goes into the module itself; nothing else to install.
nanobind_add_module(clshade_python NB_STATIC src/module.cpp)
set_target_properties(clshade_python PROPERTIES OUTPUT_NAME _core)
target_compile_definitions(clshade_python PRIVATE CLSHADE_VERSION="${PROJECT_VERSION}")
target_compile_options(clshade_python PRIVATE -Wall -Wextra)
# The core library, linked statically (it is built with position-independent code). The image
# and G-buffer I/O is a library of its own where the tree has one.
target_link_libraries(clshade_python PRIVATE clshade)
if(TARGET clshade::io)
  target_link_libraries(clshade_python PRIVATE clshade::io)
elseif(TARGET clshade_io)
  target_link_libraries(clshade_python PRIVATE clshade_io)
endif()

install(TARGETS clshade_python LIBRARY DESTINATION clshade COMPONENT python)
# The background builder goes with the module: the paths the library was built with (an install
# prefix, this build tree) are gone once the wheel is installed, and without a helper the
# background builds run on a thread of the Python process, where PoCL's compiles stall its
# launches. The package names it to the library at import (clshade/__init__.py).
install(TARGETS clshade-builder RUNTIME DESTINATION clshade COMPONENT python)
