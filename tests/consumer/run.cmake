# ctest's `package` test: installs the build tree into a scratch prefix, then configures, builds
# and runs the consumer against it with find_package. -DBUILD=<cubist build> -DWORK=<scratch>
# -DSOURCE=<this folder>; -DSUBPROJECT=<cubist source> builds it with add_subdirectory instead.
# With -DPYTHON=<python3> -DPYTHON_DIR=<site-packages under the prefix> the installed Python
# package is imported and run too. With -DINSTALLED_COMMAND=ON the installed command stylizes
# the consumer's mesh: its launcher finds the engine in the prefix's libexec folder.
foreach(step IN ITEMS BUILD WORK SOURCE)
  if(NOT DEFINED ${step})
    message(FATAL_ERROR "run.cmake needs -D${step}=...")
  endif()
endforeach()
file(REMOVE_RECURSE ${WORK})

function(run)
  execute_process(COMMAND ${ARGV} RESULT_VARIABLE status)
  if(NOT status EQUAL 0)
    message(FATAL_ERROR "failed (${status}): ${ARGV}")
  endif()
endfunction()

if(DEFINED SUBPROJECT)
  # The subproject as a shared library, where the package test has the static one.
  set(configure -DCUBIST_SOURCE_DIR=${SUBPROJECT} -DBUILD_SHARED_LIBS=ON)
else()
  run(${CMAKE_COMMAND} --install ${BUILD} --prefix ${WORK}/prefix)
  set(configure -DCMAKE_PREFIX_PATH=${WORK}/prefix)
endif()
run(${CMAKE_COMMAND} -S ${SOURCE} -B ${WORK}/build -DCMAKE_BUILD_TYPE=Release ${configure})
run(${CMAKE_COMMAND} --build ${WORK}/build -j2)
run(${WORK}/build/consumer ${WORK}/blob.obj)
if(DEFINED SUBPROJECT AND NOT EXISTS ${WORK}/build/cubist/libcubist.so)
  message(FATAL_ERROR "the subproject built no shared libcubist")
endif()
if(INSTALLED_COMMAND AND NOT DEFINED SUBPROJECT)
  run(${WORK}/prefix/bin/cubist stylize ${WORK}/blob.obj -o ${WORK}/blob_cubic.obj -q)
  if(NOT EXISTS ${WORK}/blob_cubic.obj)
    message(FATAL_ERROR "the installed command wrote no ${WORK}/blob_cubic.obj")
  endif()
endif()
if(DEFINED PYTHON AND NOT DEFINED SUBPROJECT)
  set(site ${WORK}/prefix/${PYTHON_DIR})
  foreach(file __init__.py __init__.pyi py.typed)
    if(NOT EXISTS ${site}/cubist/${file})
      message(FATAL_ERROR "not installed: ${site}/cubist/${file}")
    endif()
  endforeach()
  run(${PYTHON} ${SOURCE}/check_installed.py ${site})
endif()
