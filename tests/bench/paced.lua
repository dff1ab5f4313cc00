-- wrk script of `make bench`: paces every connection to one request per
-- $BENCH_DELAY_MS (with 32 connections, 3.2 ms is 10,000 requests/s), so
-- that latency is measured at a given rate rather than at saturation.
-- With $BENCH_PACED_CASE set, every request submits that case as a job.
local delay_ms = tonumber(os.getenv("BENCH_DELAY_MS") or "3.2")
local case = os.getenv("BENCH_PACED_CASE")
if case and case ~= "" then
    wrk.method = "POST"
    wrk.headers["Content-Type"] = "application/json"
    local f = assert(io.open(case, "r"))
    wrk.body = f:read("*a")
    f:close()
end

function delay()
    return delay_ms
end
