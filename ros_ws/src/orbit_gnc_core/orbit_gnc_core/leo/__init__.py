"""LEO orbit correction (paper 000): force model, truth plant, closed-loop simulation."""
