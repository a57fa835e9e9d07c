# Eigen3::Eigen without network access: reuse a parent's target, then the cmeel-eigen wheel
# (a build requirement of the Python package), then the system's package.
if(NOT TARGET Eigen3::Eigen)
  find_package(Python COMPONENTS Interpreter QUIET)
  if(Python_Interpreter_FOUND)
    execute_process(
      COMMAND
        "${Python_EXECUTABLE}" -c
        "import sys,os;print(';'.join(os.path.join(p,'cmeel.prefix') for p in sys.path if os.path.isdir(os.path.join(p,'cmeel.prefix'))))"
      OUTPUT_VARIABLE _strideplan_cmeel
      OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
    list(APPEND CMAKE_PREFIX_PATH ${_strideplan_cmeel})
  endif()
  find_package(Eigen3 3.3 CONFIG REQUIRED)
endif()
