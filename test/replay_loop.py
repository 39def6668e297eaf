"""Feeding a whole bag from a manually paced BagReplay into an evaluator, in-process."""


def replay_whole_bag(executor, replay, evaluator, spin_until, *, burst: int) -> None:
    """Publish ``replay``'s bag ``burst`` messages at a time, spinning ``executor`` until the
    evaluator has taken each burst (every spin bounded), once the two have matched."""
    assert spin_until(executor, lambda: replay.publisher.get_subscription_count() > 0, 5.0)
    while not replay.done:
        sent = replay.publish_burst(burst)
        target = replay.published
        assert spin_until(executor, lambda t=target: evaluator.received_messages >= t, 10.0)
        if sent == 0:
            break
