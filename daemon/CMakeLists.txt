# horizond (the acquisition daemon) is built here once the sequencer lands (issue 7).
