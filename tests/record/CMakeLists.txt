# Tests of record/: the MCAP writer/reader (round trip, truncation, corruption, foreign files), the field tables
# and JSON codec; and our files read by the MCAP project's own reader (mcap_reference/, README.md there).
if(NOT TARGET locomanip_record)
  return()
endif()

locomanip_add_gtest(record_unit_test
  SOURCES mcap_test.cpp codec_test.cpp
  LIBS locomanip_record)
