/* PNanoVDB.h as OpenCL C: filled in when NanoVDB device support lands. */
