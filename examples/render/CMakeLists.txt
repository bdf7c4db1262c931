# The renderers: prt-render (headless, OSMesa) and prt-view (a GLFW window), sharing the code
# that reads a bake and draws it with OpenGL 3.3 core. Both land in build/bin/.
find_path(OSMESA_INCLUDE_DIR GL/osmesa.h)
find_library(OSMESA_LIBRARY OSMesa)
find_path(GLCOREARB_INCLUDE_DIR GL/glcorearb.h)
find_package(glfw3 3.3 QUIET)

# The image encoders (PNG, GIF, sRGB), the false colours and legend of --show error, and output
# files need no OpenGL: a library of their own, which the tests link (tests/test_render.cpp tests
# the GIF encoder, sRGB and the legend directly).
add_library(prt_render_image STATIC image_io.cpp false_colour.cpp)
target_include_directories(prt_render_image PUBLIC ${CMAKE_CURRENT_SOURCE_DIR} PRIVATE ${STB_INCLUDE_DIR})
target_link_libraries(prt_render_image PUBLIC prt ${STB_LIBRARY})
target_compile_options(prt_render_image PRIVATE -Wall -Wextra -Wno-missing-field-initializers)
if(TARGET prt_tests)
  target_link_libraries(prt_tests PRIVATE prt_render_image)
endif()

if(NOT GLCOREARB_INCLUDE_DIR)
  message(WARNING "GL/glcorearb.h not found (libgl-dev): prt-render and prt-view are not built")
  return()
endif()

# The WebGL page of prt-render --html: web/viewer.html and web/viewer.js, kept as files of their
# own (reviewable, lintable), embedded into a generated header at build time.
set(PRT_WEB_ASSETS ${CMAKE_CURRENT_BINARY_DIR}/generated/web_assets.hpp)
add_custom_command(OUTPUT ${PRT_WEB_ASSETS}
  COMMAND ${CMAKE_COMMAND} -DHTML=${CMAKE_CURRENT_SOURCE_DIR}/web/viewer.html -DJS=${CMAKE_CURRENT_SOURCE_DIR}/web/viewer.js
          -DOUT=${PRT_WEB_ASSETS} -P ${CMAKE_CURRENT_SOURCE_DIR}/web/embed.cmake
  DEPENDS web/viewer.html web/viewer.js web/embed.cmake
  COMMENT "Embedding the WebGL viewer (examples/render/web)")

add_library(prt_render_common STATIC bake.cpp gl.cpp html.cpp options.cpp renderer.cpp ${PRT_WEB_ASSETS})
target_include_directories(prt_render_common PUBLIC ${CMAKE_CURRENT_SOURCE_DIR} ${GLCOREARB_INCLUDE_DIR}
                           PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/generated)
# apps/common: option values and the one-line error contract shared with prt. A texel bake's
# transport_texels.exr (--texels) is read by the library (prt_transport_read_exr).
target_link_libraries(prt_render_common PUBLIC prt prt_render_image prt_apps_common)
target_compile_options(prt_render_common PRIVATE -Wall -Wextra -Wno-missing-field-initializers)
if(TARGET prt_tests)
  # tests/test_render.cpp checks the texel bake's CPU reference (bake.hpp's texel_colour).
  target_link_libraries(prt_tests PRIVATE prt_render_common)
  target_compile_definitions(prt_tests PRIVATE PRT_TEST_RENDER_COMMON=1)
endif()

if(OSMESA_INCLUDE_DIR AND OSMESA_LIBRARY)
  add_executable(prt_render render_main.cpp)
  target_include_directories(prt_render PRIVATE ${OSMESA_INCLUDE_DIR})
  target_link_libraries(prt_render PRIVATE prt_render_common ${OSMESA_LIBRARY})
  target_compile_options(prt_render PRIVATE -Wall -Wextra -Wno-missing-field-initializers)
  set_target_properties(prt_render PROPERTIES OUTPUT_NAME prt-render)
  install(TARGETS prt_render RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
  if(TARGET prt_tests)
    add_dependencies(prt_tests prt_render)  # tests/test_render.cpp runs it
  endif()
else()
  message(WARNING "OSMesa not found (libosmesa6-dev): prt-render is not built")
endif()

if(glfw3_FOUND)
  add_executable(prt_view view_main.cpp)
  target_link_libraries(prt_view PRIVATE prt_render_common glfw)
  target_compile_options(prt_view PRIVATE -Wall -Wextra -Wno-missing-field-initializers)
  set_target_properties(prt_view PROPERTIES OUTPUT_NAME prt-view)
  install(TARGETS prt_view RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
  if(TARGET prt_tests)
    add_dependencies(prt_tests prt_view)
  endif()
else()
  message(WARNING "GLFW 3.3 not found (libglfw3-dev): prt-view is not built")
endif()
