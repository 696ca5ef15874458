;; The same facts on both sides: one dirty mug, a dishwasher with power.
(define (problem clean-the-mug)
  (:domain kitchen)
  (:objects
    mug-1 - mug
    dishwasher - appliance)
  (:init
    (dirty mug-1)
    (plugged-in dishwasher))
  (:goal (clean mug-1)))
