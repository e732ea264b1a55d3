# The Blender add-on as Preferences > Add-ons > Install takes it: build/cubist_blender.zip with
# the add-on (blender/cubist_blender/) and the Python module built here, so it fits a Blender
# whose Python is the one the module was built for (Debian's blender runs /usr/bin/python3).
set(addon_sources __init__.py module.py operators.py panel.py solve.py)
set(stage ${CMAKE_CURRENT_BINARY_DIR}/stage)
set(zip ${PROJECT_BINARY_DIR}/cubist_blender.zip)
list(TRANSFORM addon_sources PREPEND ${CMAKE_CURRENT_SOURCE_DIR}/cubist_blender/ OUTPUT_VARIABLE addon_paths)
set(package ${PROJECT_SOURCE_DIR}/python/cubist)
add_custom_command(
  OUTPUT ${zip}
  COMMAND ${CMAKE_COMMAND} -E rm -rf ${stage}
  COMMAND ${CMAKE_COMMAND} -E make_directory ${stage}/cubist_blender/cubist
  COMMAND ${CMAKE_COMMAND} -E copy ${addon_paths} ${stage}/cubist_blender/
  COMMAND ${CMAKE_COMMAND} -E copy ${package}/__init__.py ${package}/__init__.pyi ${package}/py.typed
          ${package}/style_file.py
          $<TARGET_FILE:cubist_python> ${stage}/cubist_blender/cubist/
  COMMAND ${CMAKE_COMMAND} -E rm -f ${zip}
  COMMAND ${CMAKE_COMMAND} -E chdir ${stage} ${CMAKE_COMMAND} -E tar cf ${zip} --format=zip cubist_blender
  DEPENDS ${addon_paths} ${package}/__init__.py ${package}/__init__.pyi ${package}/style_file.py cubist_python
  COMMENT "Packing the Blender add-on into cubist_blender.zip"
  VERBATIM)
add_custom_target(cubist_blender_zip ALL DEPENDS ${zip})
