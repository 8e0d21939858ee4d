# core/readers/: file readers (C3D, TRC, MOT/STO, CSV) from bytes in memory
# to sl_trial. One file per format; the library is every .c here.
file(GLOB srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.c)
if(srcs)
  add_library(sl_readers STATIC ${srcs})
  target_link_libraries(sl_readers PUBLIC sl_core m)
endif()
