"""What people look at: Rerun recordings of finished runs (`rerun_view`), live Rerun logging from training
(`live`), and MCAP recordings of the wire that replay and validate (`mcap_record`)."""
