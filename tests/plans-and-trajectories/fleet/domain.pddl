; Trucks carry cargo between places.  A truck burns fuel by distance times
; its own burn rate and may only drive with enough fuel; it refuels to its
; tank size at a depot; its load may never exceed its load limit.
; (After the IPC depots and zenotravel domains, numeric version.)
(define (domain fleet)
  (:requirements :strips :typing :numeric-fluents)
  (:types place truck cargo - object
          depot city - place)
  (:predicates
    (at ?t - truck ?p - place)
    (cargo-at ?c - cargo ?p - place)
    (in ?c - cargo ?t - truck)
    (road ?from ?to - place))
  (:functions
    (fuel ?t - truck)
    (tank ?t - truck)
    (burn ?t - truck)
    (payload ?t - truck)
    (payload-limit ?t - truck)
    (weight ?c - cargo)
    (distance ?from ?to - place)
    (fuel-used))

  (:action drive
    :parameters (?t - truck ?from ?to - place)
    :precondition (and (at ?t ?from) (road ?from ?to)
                       (>= (fuel ?t) (* (distance ?from ?to) (burn ?t))))
    :effect (and (not (at ?t ?from)) (at ?t ?to)
                 (decrease (fuel ?t) (* (distance ?from ?to) (burn ?t)))
                 (increase (fuel-used) (* (distance ?from ?to) (burn ?t)))))

  (:action load
    :parameters (?c - cargo ?t - truck ?p - place)
    :precondition (and (at ?t ?p) (cargo-at ?c ?p)
                       (<= (+ (payload ?t) (weight ?c)) (payload-limit ?t)))
    :effect (and (not (cargo-at ?c ?p)) (in ?c ?t)
                 (increase (payload ?t) (weight ?c))))

  (:action unload
    :parameters (?c - cargo ?t - truck ?p - place)
    :precondition (and (at ?t ?p) (in ?c ?t))
    :effect (and (not (in ?c ?t)) (cargo-at ?c ?p)
                 (decrease (payload ?t) (weight ?c))))

  (:action refuel
    :parameters (?t - truck ?d - depot)
    :precondition (and (at ?t ?d) (< (fuel ?t) (tank ?t)))
    :effect (assign (fuel ?t) (tank ?t))))
