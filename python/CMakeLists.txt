# The Python package geo: pure Python over libgeo's shared library (ctypes),
# so there is nothing to compile here: the build finds the interpreter the
# tests and the install use, and `cmake --install` copies the package into
# that interpreter's site directory under the prefix, with a _config.py that
# finds the installed libgeo.so.0 relative to itself.
#
# The interpreter: GEO_PYTHON_EXECUTABLE, else the first python3 that has
# numpy, trying Debian's /usr/bin/python3 before PATH (a pyenv or venv
# python3 first on PATH often lacks numpy). Without one the package is still
# installed; its tests skip.
set(GEO_PYTHON_PACKAGE_FILES
  geo/__init__.py
  geo/__init__.pyi
  geo/_errors.py
  geo/_extra.py
  geo/_lib.py
  geo/_mesh.py
  geo/_ops.py
  geo/_scene.py
  geo/_terrain.py
  geo/py.typed)
foreach(f ${GEO_PYTHON_PACKAGE_FILES})
  if(NOT EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${f})
    message(FATAL_ERROR "python/CMakeLists.txt lists ${f}, which does not exist")
  endif()
endforeach()

set(GEO_PYTHON_EXECUTABLE "" CACHE FILEPATH "Python interpreter for the geo package (default: a python3 with numpy)")
if(NOT GEO_PYTHON_EXECUTABLE)
  find_program(GEO_PYTHON_PATH_PYTHON3 python3)
  foreach(candidate /usr/bin/python3 ${GEO_PYTHON_PATH_PYTHON3})
    if(EXISTS "${candidate}" AND NOT GEO_PYTHON_EXECUTABLE)
      execute_process(COMMAND "${candidate}" -c "import numpy" RESULT_VARIABLE rc OUTPUT_QUIET ERROR_QUIET)
      if(rc EQUAL 0)
        set(GEO_PYTHON_EXECUTABLE "${candidate}" CACHE FILEPATH
            "Python interpreter for the geo package (default: a python3 with numpy)" FORCE)
      endif()
    endif()
  endforeach()
endif()
set(GEO_PYTHON_HAVE_PYTEST OFF)
if(GEO_PYTHON_EXECUTABLE)
  execute_process(COMMAND "${GEO_PYTHON_EXECUTABLE}" -c "import pytest" RESULT_VARIABLE rc OUTPUT_QUIET ERROR_QUIET)
  if(rc EQUAL 0)
    set(GEO_PYTHON_HAVE_PYTEST ON)
  endif()
  # lib/python3.11/dist-packages on Debian (what its python3 reads under
  # /usr/local and /usr), lib/python3.X/site-packages elsewhere.
  execute_process(COMMAND "${GEO_PYTHON_EXECUTABLE}" -c
    "import sys, sysconfig; d = 'dist-packages' if 'dist-packages' in sysconfig.get_path('purelib') else 'site-packages'; print(f'lib/python{sys.version_info[0]}.{sys.version_info[1]}/{d}', end='')"
    OUTPUT_VARIABLE GEO_PYTHON_DEFAULT_SITEDIR RESULT_VARIABLE rc)
  message(STATUS "geo Python package: ${GEO_PYTHON_EXECUTABLE} (pytest: ${GEO_PYTHON_HAVE_PYTEST})")
else()
  message(STATUS "geo Python package: no python3 with numpy found; its tests will skip")
endif()
if(NOT GEO_PYTHON_DEFAULT_SITEDIR)
  set(GEO_PYTHON_DEFAULT_SITEDIR lib/python3/dist-packages)
endif()
set(GEO_PYTHON_SITEDIR "${GEO_PYTHON_DEFAULT_SITEDIR}" CACHE STRING
    "Where cmake --install puts the geo package, relative to the prefix (or absolute)")

set(GEO_PYTHON_EXECUTABLE "${GEO_PYTHON_EXECUTABLE}" PARENT_SCOPE)
set(GEO_PYTHON_HAVE_PYTEST "${GEO_PYTHON_HAVE_PYTEST}" PARENT_SCOPE)

foreach(f ${GEO_PYTHON_PACKAGE_FILES})
  list(APPEND GEO_PYTHON_INSTALL_FILES ${CMAKE_CURRENT_SOURCE_DIR}/${f})
endforeach()
install(FILES ${GEO_PYTHON_INSTALL_FILES} DESTINATION ${GEO_PYTHON_SITEDIR}/geo)
# _config.py names the installed library relative to the package, so the
# installed tree can move as a whole; written at install time, when the
# prefix (cmake --install --prefix) is known.
install(CODE "
  set(pkg \"${GEO_PYTHON_SITEDIR}/geo\")
  set(libdir \"${CMAKE_INSTALL_LIBDIR}\")
  if(NOT IS_ABSOLUTE \"\${pkg}\")
    set(pkg \"\${CMAKE_INSTALL_PREFIX}/\${pkg}\")
  endif()
  if(NOT IS_ABSOLUTE \"\${libdir}\")
    set(libdir \"\${CMAKE_INSTALL_PREFIX}/\${libdir}\")
  endif()
  file(RELATIVE_PATH rel \"\${pkg}\" \"\${libdir}/libgeo.so.${PROJECT_VERSION_MAJOR}\")
  file(WRITE \"\$ENV{DESTDIR}\${pkg}/_config.py\"
    \"# Written by cmake --install: where the installed libgeo is, relative to this file.\\n\"
    \"import os\\n\"
    \"LIBRARY = os.path.normpath(os.path.join(os.path.dirname(os.path.abspath(__file__)), '\${rel}'))\\n\")
  message(STATUS \"Installing: \$ENV{DESTDIR}\${pkg}/_config.py (libgeo: \${rel})\")
")
