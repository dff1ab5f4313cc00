-- wrk script of `make bench`: every request submits the case in the file
-- named by $BENCH_CASE (the example piston gap) as a new job.
wrk.method = "POST"
wrk.headers["Content-Type"] = "application/json"
local f = assert(io.open(os.getenv("BENCH_CASE"), "r"))
wrk.body = f:read("*a")
f:close()
