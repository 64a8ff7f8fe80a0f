# The Python module: `import activecal` (python/activecal/__init__.py over
# the extension _activecal, python/activecal_module.cc), built into
# build/python/activecal/ and installed into Python's dist-packages under the
# prefix. pybind11 and numpy from Debian (pybind11-dev, python3-numpy); the
# interpreter is Debian's /usr/bin/python3 where there is one, so that a
# python3 earlier on PATH (pyenv, a venv without numpy) is not picked.
if(NOT DEFINED Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python3_EXECUTABLE /usr/bin/python3)
endif()
find_package(Python3 COMPONENTS Interpreter Development.Module NumPy)
find_package(pybind11 CONFIG QUIET)
if(NOT Python3_FOUND OR NOT Python3_NumPy_FOUND OR NOT pybind11_FOUND)
  message(STATUS "activecal: no Python module (pybind11-dev, python3-dev and python3-numpy are needed)")
  return()
endif()
set(PYTHON_EXECUTABLE ${Python3_EXECUTABLE})
pybind11_add_module(activecal_python MODULE NO_EXTRAS activecal_module.cc)
target_link_libraries(activecal_python PRIVATE activecal::activecal)
set_target_properties(activecal_python PROPERTIES OUTPUT_NAME _activecal
                      LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/python/activecal)
add_custom_command(TARGET activecal_python POST_BUILD
                   COMMAND ${CMAKE_COMMAND} -E copy ${CMAKE_CURRENT_SOURCE_DIR}/activecal/__init__.py
                           ${PROJECT_BINARY_DIR}/python/activecal/__init__.py)
# Debian's interpreter reads PREFIX/lib/python3/dist-packages for /usr and
# PREFIX/lib/python3.X/dist-packages for any other prefix (/usr/local).
if(CMAKE_INSTALL_PREFIX STREQUAL "/usr")
  set(activecal_python_default lib/python3/dist-packages)
else()
  set(activecal_python_default lib/python${Python3_VERSION_MAJOR}.${Python3_VERSION_MINOR}/dist-packages)
endif()
set(ACTIVECAL_PYTHON_INSTALL_DIR ${activecal_python_default} CACHE STRING
    "where the activecal Python package is installed, relative to the prefix")
# _paths.py: the image codecs module seen from the package's folder, in this
# build (bin/) and in the install (LIBDIR/activecal/; relative, so that an
# installed tree may move).
file(RELATIVE_PATH activecal_codec_from_package "${CMAKE_INSTALL_PREFIX}/${ACTIVECAL_PYTHON_INSTALL_DIR}/activecal"
     "${CMAKE_INSTALL_FULL_LIBDIR}/activecal/libactivecal_image_codec.so")
file(WRITE ${PROJECT_BINARY_DIR}/python/activecal/_paths.py
     "CODEC_MODULE = \"../../bin/libactivecal_image_codec.so\"\n")
file(WRITE ${PROJECT_BINARY_DIR}/python/install/_paths.py "CODEC_MODULE = \"${activecal_codec_from_package}\"\n")
install(TARGETS activecal_python LIBRARY DESTINATION ${ACTIVECAL_PYTHON_INSTALL_DIR}/activecal COMPONENT python)
install(FILES activecal/__init__.py ${PROJECT_BINARY_DIR}/python/install/_paths.py
        DESTINATION ${ACTIVECAL_PYTHON_INSTALL_DIR}/activecal COMPONENT python)
set(ACTIVECAL_PYTHON_FOUND ON PARENT_SCOPE)
set(ACTIVECAL_PYTHON_EXECUTABLE ${Python3_EXECUTABLE} PARENT_SCOPE)
