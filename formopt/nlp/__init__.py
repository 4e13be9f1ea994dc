"""Transcription of the models into NLPs, and the design problems solved with Ipopt."""
