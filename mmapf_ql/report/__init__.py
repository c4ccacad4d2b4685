"""Fleet reports (``mmapf-ql report``): every event of a plan as a question, answered on local
worker processes or Ray actors, kept as JSON lines (resumable) and shown as one HTML page."""
