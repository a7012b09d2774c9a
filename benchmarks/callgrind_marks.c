/* Client requests of callgrind for benchmarks/bench_instructions.py, called through ctypes: count only
 * the steps between yade_ext_count_start() and yade_ext_count_stop(). Outside valgrind every request is a
 * no-op sequence of instructions, so the library is harmless in a plain run. */
#include <valgrind/callgrind.h>

void yade_ext_count_start(void)
{
	CALLGRIND_START_INSTRUMENTATION;
	CALLGRIND_ZERO_STATS;
}

void yade_ext_count_stop(void)
{
	CALLGRIND_DUMP_STATS_AT("counted steps");
	CALLGRIND_STOP_INSTRUMENTATION;
}
