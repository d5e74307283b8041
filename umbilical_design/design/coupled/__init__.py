"""The coupled platform's linearised and sampled loops and their proof over the workspace."""
