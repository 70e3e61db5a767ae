# Python 3 with numpy and pybind11, all from Debian 12 (python3-dev, python3-numpy, pybind11-dev). Sets
# INDOORMAP_PYTHON_FOUND when all three are there; the module is then built (INDOORMAP_BUILD_PYTHON).
#
# Debian's interpreter is preferred: it is the one python3-numpy and python3-pytest are installed for, while
# a python3 earlier on PATH (pyenv, conda) may lack them. -DPython3_EXECUTABLE=... chooses another.
if(NOT DEFINED Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python3_EXECUTABLE /usr/bin/python3)
endif()
find_package(Python3 3.9 QUIET COMPONENTS Interpreter Development.Module NumPy)
if(Python3_FOUND)
  find_package(pybind11 2.10 CONFIG QUIET)
endif()
if(Python3_FOUND AND Python3_NumPy_FOUND AND pybind11_FOUND)
  set(INDOORMAP_PYTHON_FOUND TRUE)
  message(STATUS "Python module: ${Python3_EXECUTABLE} ${Python3_VERSION}, numpy ${Python3_NumPy_VERSION}, pybind11 ${pybind11_VERSION}")
else()
  set(INDOORMAP_PYTHON_FOUND FALSE)
  message(STATUS "Python module: not built (needs python3-dev, python3-numpy and pybind11-dev)")
endif()
