"""The gain file: schema, sections, io, update, digests."""
