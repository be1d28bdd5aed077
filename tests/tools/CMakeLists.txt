# The offline tools: the signal CSV reader (RFC 4180) and the differentiator run over a signal.
dorsa_add_test(dorsa_tools_test
  SOURCES signal_csv_test.cpp
  LIBS dorsa_engine_tools)
