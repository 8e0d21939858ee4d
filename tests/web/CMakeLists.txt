# tests/web/: browser tests of the front end (web/) in real headless
# Chromium against the real strikelab server (run.mjs starts it on a free
# port with a temporary database and web/dist). Needs node, Debian's
# chromium and web/node_modules (scripts/setup.sh test installs them and
# builds web/dist); without them the test is skipped (exit 77).
find_program(SL_NODE node)
if(NOT SL_NODE)
  message(WARNING "node not found: the browser tests are not run (scripts/setup.sh test installs it)")
  return()
endif()
# sl_browser_test(NAME SCRIPT TIMEOUT): one browser test, node SCRIPT against
# the built server and web/dist, screenshots into tests/web-out; a test that
# needs ../shared reads --shared and skips (77) where it is absent
function(sl_browser_test name script timeout)
  add_test(NAME web/${name}
    COMMAND ${SL_NODE} ${CMAKE_CURRENT_SOURCE_DIR}/${script}
            --bin $<TARGET_FILE:strikelab>
            --web ${CMAKE_SOURCE_DIR}/web/dist
            --out ${CMAKE_BINARY_DIR}/tests/web-out
            --shared ${SL_SHARED_DIR})
  set_tests_properties(web/${name} PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT ${timeout}
    LABELS "web;browser")
endfunction()

# every page with demo-like data and the real files (run.mjs)
sl_browser_test(browser run.mjs 600)
# the marker map editor with a real treadmill trial (skipped without ../shared)
sl_browser_test(markermap markermap.mjs 300)
# the front end's pure modules in node: no browser, no server (the model from
# `strikelab model`, the body of GET /api/v1/model)
add_test(NAME web/unit COMMAND ${SL_NODE} ${CMAKE_CURRENT_SOURCE_DIR}/unit.mjs --bin $<TARGET_FILE:strikelab>)
set_tests_properties(web/unit PROPERTIES TIMEOUT 60 LABELS "web")
# the views' function lengths (rollup's parser): no render longer than 60 lines
add_test(NAME web/fnlen COMMAND ${SL_NODE} ${CMAKE_CURRENT_SOURCE_DIR}/fnlen.mjs)
set_tests_properties(web/fnlen PROPERTIES TIMEOUT 60 SKIP_RETURN_CODE 77 LABELS "web")
# an edit changes only what the person changed: trial, subject, marker map
sl_browser_test(edits edits.mjs 300)
# the Statistics page's units, left-out counts and t-test pair on a fixture
# of five synthetic runners (strikelab synth; no ../shared needed)
sl_browser_test(stats stats.mjs 300)
# the static trial as a step of Upload (guessed from its frames, attached,
# the subject's running trials re-analysed) and its landmarks in the marker-map
# editor (RBDS001; skipped without ../shared)
sl_browser_test(static static.mjs 300)
# warnings in words with the control that fixes them, a settings change's
# before/after, and the file's own time with t = 0 as a toggle (Qualisys.c3d)
sl_browser_test(words words.mjs 300)
# the file's own events (C3D EVENT) on the force plot and in the strike
# table, shifted with the time base; the report's and CSVs' time base
# (PiG_Motion3_FF.c3d; skipped without ../shared)
sl_browser_test(events events.mjs 300)
