# The link's codec throughput (Google Benchmark). The link's latencies over a real
# pseudo-terminal are a timed command, link_bench.sh (docs/performance.md).
dorsa_add_bench(device_codec_bench
  SOURCES codec_bench.cpp
  LIBS dorsa_device_codec)
