"""The application: the design pipeline, reports and the command line."""
